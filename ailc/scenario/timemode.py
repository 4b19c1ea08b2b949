"""The scenario's ``time`` settings: the two time modes, the continuous mode's solver settings,
and what the continuous mode can fly, from the capabilities the plant and controller classes
declare (:attr:`Plant.continuous`, :attr:`Controller.continuous`). Reading a scenario needs
this module, not the continuous closed loop itself (:mod:`ailc.flying.continuous`, which flies it).
"""

from __future__ import annotations

from dataclasses import dataclass

from ailc.core import schema
from ailc.core.registry import CONTROLLER_GROUP, PLANT_GROUP, controller_class, names, plant_class

__all__ = ["MODES", "METHODS", "SolverSettings", "validate_solver", "check_scenario"]

#: values of ``time.mode``
MODES = ("sampled", "continuous")
#: stiff-capable solve_ivp methods ``time.solver.method`` may name
METHODS = ("Radau", "BDF", "LSODA")


@dataclass(frozen=True)
class SolverSettings:
    """solve_ivp's method and tolerances for ``time.mode: continuous`` (``time.solver``).

    rtol is relative; atol absolute, in each state's unit (rad, rad/s, the estimates' units).
    """

    method: str = "LSODA"
    rtol: float = 1e-8
    atol: float = 1e-10

    def text(self) -> str:
        return f"solve_ivp {self.method}, rtol {self.rtol:g}, atol {self.atol:g}"


_SOLVER = schema.fields({"method": schema.choice(METHODS), "rtol": schema.positive, "atol": schema.positive})


@schema.with_json(_SOLVER.json)
def validate_solver(path: str, v) -> dict:
    """The scenario's ``time.solver`` mapping: method (Radau | BDF | LSODA), rtol, atol (> 0)."""
    return _SOLVER(path, v)


def _able(group: str, load) -> str:
    """The registered names whose class declares the continuous capability, "a or b"."""
    return " or ".join(n for n in names(group) if getattr(load(n), "continuous", False))


def check_scenario(time_section: dict, plant_cls, controller_cls, controller, dist) -> None:
    """One-line errors (ScenarioError naming the key) for what the continuous mode cannot fly:
    a plant or controller class without the capability, a controller configuration it refuses
    (:meth:`Controller.continuous_refusal`), a disturbance defined per sample."""
    if time_section.get("mode", "sampled") != "continuous":
        if "solver" in time_section:
            schema.fail("time.solver", "is read only with time.mode: continuous")
        return
    if not plant_cls.continuous:
        schema.fail(
            "time.mode",
            f"continuous needs plant.type {_able(PLANT_GROUP, plant_class)}, got "
            f"{plant_cls.kind} ({plant_cls.sampled_only})",
        )
    if not controller_cls.continuous:
        schema.fail(
            "time.mode",
            f"continuous flies the AILC (controller.type "
            f"{_able(CONTROLLER_GROUP, controller_class)}), got {controller_cls.kind}",
        )
    why = controller_cls.continuous_refusal(controller)
    if why:
        schema.fail("time.mode", f"continuous needs {why}")
    sampled_parts = [p for p in ("gust", "cosine_gust", "sensor", "actuator") if getattr(dist, p) is not None]
    if sampled_parts:
        schema.fail(
            "time.mode",
            f"continuous flies no {', '.join(sampled_parts)} disturbance "
            "(they are defined per sample); only initial_error",
        )
