"""The house: the Plant and Controller contracts, the registry, wrappers, typed facts, the one
verdict engine's building blocks, the stores, with_overrides, and the rules the code keeps
(no import cycle, ``ailc`` never imports ``jsbsim_bridge``, lines <= 110, short functions)."""

from __future__ import annotations

import ast
import pathlib

import numpy as np
import pytest

from ailc.campaign import build_controller, run_campaign
from ailc.cli import main
from ailc.control import check_controller
from ailc.control.ailc import AILC
from ailc.errors import ScenarioError
from ailc.plants import Assumption3, ModelParams, PlantFacts, check_plant
from ailc.plants.reduced import ReducedPlant
from ailc.plants.wrappers import InputMeter
from ailc.registry import CONTROLLER_GROUP, PLANT_GROUP, controller_class, names, plant_class
from ailc.scenario import build_plant, load_scenario, parse_scenario
from ailc.store import MemoryStore
from ailc.verdicts import REDUCED_BAR, Finding, LearningBar
from conftest import REPO, write_yaml

P737 = ModelParams(Lbar_a=0.641, Lbar_0=9.80665 / 200.0, M_alpha=-2.635, M_q=-1.03, M_delta=2.436, g=9.80665)


# --- contracts and registry ---------------------------------------------------------------------

@pytest.mark.parametrize("name", ["paper", "paper_tuned", "jsbsim_737", "jsbsim_A320",
                                  "jsbsim_737_paper_gains"])
def test_check_controller_passes_for_every_shipped_controller(name):
    s = load_scenario(REPO / "scenarios" / f"{name}.yaml")
    bounds = Assumption3(a1_min=0.4, a1_max=0.9, a3_min=1.5, a3_max=3.4)
    ctl = controller_class(s.controller_type).build(s.controller, s.dt, bounds)
    check_controller(ctl, s.dt)


def test_check_controller_catches_a_controller_that_breaks_a_rule(small):
    s = parse_scenario(small)
    ctl = AILC(s.controller, s.dt)

    class Forgetful(AILC):          # rule 4 broken: load_state does nothing
        def load_state(self, state):
            pass

    bad = Forgetful(s.controller, s.dt)
    check_controller(ctl, s.dt)
    with pytest.raises(AssertionError, match="two flights from one state differ"):
        check_controller(bad, s.dt)


def test_check_plant_passes_for_the_reduced_model_and_its_wrapper():
    plant = ReducedPlant(P737, dt=0.02, substeps=2)
    check_plant(plant)
    check_plant(InputMeter(plant, (-0.01, 0.01)))


def test_registry_names_and_one_line_errors(small, chdir_tmp, capsys):
    assert {"reduced", "jsbsim"} <= set(names(PLANT_GROUP)) and "ailc" in names(CONTROLLER_GROUP)
    assert plant_class("reduced") is ReducedPlant and controller_class("ailc") is AILC
    small["controller"]["type"] = "pid"
    f = write_yaml(chdir_tmp / "s.yaml", small)
    assert main(["validate", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"{f}: controller.type: unknown controller 'pid' "
                   "(installed: ailc, ailc_no_learning, lqr, pd_ilc)"]


def test_controller_type_ailc_is_the_default(small):
    a = parse_scenario(small)
    small["controller"]["type"] = "ailc"
    b = parse_scenario(small)
    assert a.controller_type == b.controller_type == "ailc"
    assert {k: v for k, v in b.data["controller"].items() if k != "type"} == a.data["controller"]


# --- wrappers and facts ----------------------------------------------------------------------------

def test_input_meter_is_compiled_on_a_compiled_plant_and_python_on_a_python_one():
    plant = ReducedPlant(P737, dt=0.02)
    step = InputMeter(plant, (-0.01, 0.01)).kernel().step
    assert hasattr(step, "py_func")          # a numba dispatcher: the trial runs compiled end to end

    class PythonPlant(ReducedPlant):
        jit = False

        def kernel(self):
            k = super().kernel()
            return k._replace(step=k.step.py_func)

    meter = InputMeter(PythonPlant(P737, dt=0.02), (-0.01, 0.01))
    assert not hasattr(meter.kernel().step, "py_func")
    telem = np.zeros((2, 1))
    for n, u in enumerate((0.005, 0.02)):
        _, status = meter.step(u, n, telem)
        assert status == 0
    assert telem[:, 0].tolist() == [0.0, 1.0]


def test_plant_facts_round_trip_and_assumption3():
    f = PlantFacts("jsbsim", "JSBSim 737", 1 / 120, (0.0, 0.0, 0.0), (-0.2, 0.3),
                   Assumption3(a1_min=0.4, a1_max=0.9), P737, {"VT_trim": 200.0}, (("plant", "x"),),
                   {"a": [1, 2]})
    assert PlantFacts.from_json(f.to_json()) == f
    b = Assumption3(a1_min=0.4, a1_max=0.6, a3_min=1.0)
    assert b.check(P737) == ["a1 = 0.641 > a1_max = 0.6"]
    assert b.inside(P737) == {"a1": False, "a3": True}
    assert b.missing() == ["a3_max"] and not Assumption3() and Assumption3().or_else(b) is b


def test_learning_bar_and_finding():
    with pytest.raises(ValueError, match="verdict must be one of"):
        Finding("x", "maybe", "text")
    assert Finding("x", "yes", "t").ok and not Finding("x", "partly", "t").ok
    good = {"z1_ratio": 0.01, "u_growth": 1.0, "diverged_trial": None}
    assert REDUCED_BAR.met(good, 10, 10)
    assert not REDUCED_BAR.met(good, 9, 10)                         # not every planned trial
    assert not REDUCED_BAR.met({**good, "diverged_trial": 3}, 10, 10)
    bar = LearningBar("t", z1_ratio=0.2, max_abs_dV=1.0, min_trials=50)
    assert not bar.met({"z1_ratio": 0.1, "diverged_trial": None}, 60, 60)   # max_abs_dV missing: not met
    assert bar.met({"z1_ratio": 0.1, "max_abs_dV": 0.5, "diverged_trial": None}, 60, 60)


# --- scenario overrides and stores -------------------------------------------------------------------

def test_with_overrides_sets_drops_and_revalidates(small):
    small["controller"].update(G1=0.5, G4=0.5, G6=0.5, initial={})     # scalars: they follow the node count
    s = parse_scenario(small, "small.yaml")
    s.source = "small.yaml"
    t = s.with_overrides({"plant.params.M_delta": 2.0, "controller.rbf.nodes": 5},
                         drop=("reference.ramp_tau",))
    assert t.plant["params"]["M_delta"] == 2.0 and t.controller.nodes == 5 and t.reference.ramp_tau == 0.0
    assert len(t.controller.G1) == 5 and s.plant["params"]["M_delta"] == 1.36     # the original is unchanged
    with pytest.raises(ScenarioError, match=r"^small.yaml: controller.rbf.nodes: must be >= 1, got 0$"):
        s.with_overrides({"controller.rbf.nodes": 0})
    assert s.with_overrides({"trials": 3}).resume_digest() == s.resume_digest()


def test_memory_store_gives_the_run_folders_result(small, tmp_path):
    s = parse_scenario(small).with_overrides({"trials": 3})
    on_disk = run_campaign(s, tmp_path / "run")
    store = MemoryStore()
    in_memory = run_campaign(s, store=store)
    assert in_memory.rows == on_disk.rows and np.array_equal(in_memory.state, on_disk.state)
    assert sorted(in_memory.traces) == sorted(on_disk.traces) == [1, 3]
    more = run_campaign(s.with_overrides({"trials": 5}), store=store, resume=True)
    assert [r["trial"] for r in more.rows] == [1, 2, 3, 4, 5]
    assert more.rows == run_campaign(s.with_overrides({"trials": 5})).rows
    assert run_campaign(s, store=MemoryStore(), resume=True).rows == on_disk.rows     # nothing to resume


def test_build_controller_uses_the_bounds_in_force(small):
    small["controller"]["projection"] = {"P_from_assumption3": True}
    s = parse_scenario(small)
    plant = build_plant(s, None)
    with pytest.raises(Exception, match="P_from_assumption3: the bounds of Assumption 3 lack a1_min, a1_max"):
        build_controller(s, plant.facts())
    small["controller"]["bounds"] = {"a1_min": 0.5, "a1_max": 1.0, "a3_min": 1.0, "a3_max": 2.0}
    ctl = build_controller(parse_scenario(small), plant.facts())
    assert ctl.config.P1_bounds == (1.0, 2.0) and ctl.config.P2_bounds == (0.5, 1.0)


# --- the rules the code keeps ---------------------------------------------------------------------

SOURCES = sorted(p for d in ("ailc", "jsbsim_bridge", "benchmarks", "tests")
                 for p in (REPO / d).rglob("*.py"))


def _module(path: pathlib.Path) -> str:
    name = ".".join(path.relative_to(REPO).with_suffix("").parts)
    return name[:-9] if name.endswith(".__init__") else name


def _imports(path: pathlib.Path, top_level_only: bool) -> set[str]:
    """Modules ``path`` imports (resolved; at module level only, TYPE_CHECKING blocks excluded)."""
    tree = ast.parse(path.read_text())
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    out, pkg = set(), _module(path) if path.name == "__init__.py" else _module(path).rpartition(".")[0]
    for node in nodes:
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.dump(node.test):
            continue
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = pkg.split(".")[:len(pkg.split(".")) - node.level + 1] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            out |= {mod} | {f"{mod}.{a.name}" for a in node.names}
    return out


def test_no_import_cycle_between_modules():
    mods = {_module(p): p for p in SOURCES if p.parts[len(REPO.parts)] in ("ailc", "jsbsim_bridge")}
    graph = {}
    for m, p in mods.items():
        deps = set()
        for d in _imports(p, top_level_only=True):
            parts = d.split(".")
            deps |= {q for q in (".".join(parts[:i]) for i in range(1, len(parts) + 1))
                     if q in mods and q != m and not m.startswith(q + ".")}
        graph[m] = deps

    def reach(start, seen):
        for d in graph[start]:
            if d not in seen:
                seen.add(d)
                reach(d, seen)
        return seen
    cycles = sorted(m for m in graph if m in reach(m, set()))
    assert not cycles, f"modules on an import cycle: {cycles}"


def test_ailc_never_imports_jsbsim_bridge_or_jsbsim():
    bad = [str(p.relative_to(REPO)) for p in SOURCES if p.parts[len(REPO.parts)] == "ailc"
           if any(m.split(".")[0] in ("jsbsim_bridge", "jsbsim") for m in _imports(p, top_level_only=False))]
    assert not bad, bad


def test_no_line_longer_than_110_characters():
    long = [f"{p.relative_to(REPO)}:{i}" for p in SOURCES
            for i, line in enumerate(p.read_text().splitlines(), 1)
            if len(line) > 110]
    assert not long, long


def test_no_function_over_60_lines_without_its_reason():
    """A longer function says why in a comment starting "# Long:" right after its docstring."""
    long = []
    for p in SOURCES:
        if p.parts[len(REPO.parts)] == "tests":
            continue
        lines = p.read_text().splitlines()
        for node in ast.walk(ast.parse("\n".join(lines))):
            if isinstance(node, ast.FunctionDef) and node.end_lineno - node.lineno >= 60:
                head = lines[node.lineno:node.lineno + 12]
                if not any(line.strip().startswith("# Long:") for line in head):
                    long.append(f"{p.relative_to(REPO)}:{node.lineno} {node.name}")
    assert not long, long
