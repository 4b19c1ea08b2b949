"""The house: the Plant and Controller contracts, the registry, wrappers, typed facts, the one
verdict engine's building blocks, the stores, with_overrides, and the rules the code keeps
(no import cycle, ``ailc`` never imports ``jsbsim_bridge``, lines <= 110, short functions)."""

from __future__ import annotations

import ast
import pathlib
import re

import numpy as np
import pytest
from conftest import REPO, write_yaml

from ailc.cli import main
from ailc.controllers.ailc import AILC
from ailc.controllers.base import check_controller
from ailc.core.errors import ScenarioError
from ailc.core.findings import Finding, LearningBar
from ailc.core.registry import CONTROLLER_GROUP, PLANT_GROUP, controller_class, names, plant_class
from ailc.flying.assembly import build_controller, build_plant
from ailc.flying.campaign import run_campaign
from ailc.flying.store import MemoryStore
from ailc.plants.base import Plant, check_plant
from ailc.plants.facts import Assumption3, ModelParams, PlantFacts
from ailc.plants.reduced import REDUCED_BAR, ReducedPlant
from ailc.plants.wrappers import InputMeter, PlantWrapper
from ailc.scenario.file import load_scenario, parse_scenario

P737 = ModelParams(Lbar_a=0.641, Lbar_0=9.80665 / 200.0, M_alpha=-2.635, M_q=-1.03, M_delta=2.436, g=9.80665)


# --- contracts and registry ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "name", ["paper", "paper_tuned", "jsbsim_737", "jsbsim_A320", "jsbsim_737_paper_gains"]
)
def test_check_controller_passes_for_every_shipped_controller(name):
    s = load_scenario(REPO / "scenarios" / f"{name}.yaml")
    bounds = Assumption3(a1_min=0.4, a1_max=0.9, a3_min=1.5, a3_max=3.4)
    ctl = controller_class(s.controller_type).build(s.controller, s.dt, bounds)
    check_controller(ctl, s.dt)


def test_check_controller_catches_a_controller_that_breaks_a_rule(small):
    s = parse_scenario(small)
    ctl = AILC(s.controller, s.dt)

    class Forgetful(AILC):  # rule 4 broken: load_state does nothing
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
    small["controller"]["type"] = "mpc"
    f = write_yaml(chdir_tmp / "s.yaml", small)
    assert main(["validate", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        f"{f}: controller.type: unknown controller 'mpc' "
        "(installed: ailc, ailc_no_learning, lqr, pd_ilc, pid)"
    ]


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
    assert hasattr(step, "py_func")  # a numba dispatcher: the trial runs compiled end to end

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


def test_a_wrapper_forwards_the_whole_contract_and_exposes_unwrapped():
    """Every public method and class attribute of the Plant contract is forwarded (generically, so
    a member added to the contract is too), the capabilities and the companion among them."""
    plant = ReducedPlant(P737, dt=0.02)
    inner = InputMeter(plant, (-0.01, 0.01))
    outer = InputMeter(inner, (-1.0, 1.0))
    assert outer.unwrapped is inner.unwrapped is plant.unwrapped is plant
    own = ("step", "unwrapped", "telemetry_labels", "telemetry_units", "trial_columns")  # (the wrapper's)
    for name, member in vars(Plant).items():
        if name.startswith("_") or name in own or isinstance(member, (classmethod, staticmethod)):
            continue
        assert name in vars(PlantWrapper), f"{name} is not forwarded"
    for attr in (
        "kind",
        "dt",
        "jit",
        "disturbance_inputs",
        "companion",
        "continuous",
        "sampled_only",
        "trims",
        "has_twin",
        "profile_key",
        "default_dt",
    ):
        assert getattr(outer, attr) == getattr(plant, attr), attr
    assert outer.linearise() is plant.params and outer.airspeed() == plant.params.VT
    assert outer.telemetry_labels == ("saturated", "saturated") and outer.trial_columns == ("sat_steps",) * 2
    assert ReducedPlant.companion.learning_bar is REDUCED_BAR and Plant.companion.learning_bar is None


def test_plant_facts_round_trip_and_assumption3():
    f = PlantFacts(
        "jsbsim",
        "JSBSim 737",
        1 / 120,
        (0.0, 0.0, 0.0),
        (-0.2, 0.3),
        Assumption3(a1_min=0.4, a1_max=0.9),
        P737,
        {"VT_trim": 200.0},
        (("plant", "x"),),
        {"a": [1, 2]},
    )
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
    assert not REDUCED_BAR.met(good, 9, 10)  # not every planned trial
    assert not REDUCED_BAR.met({**good, "diverged_trial": 3}, 10, 10)
    bar = LearningBar("t", z1_ratio=0.2, max_abs_dV=1.0, min_trials=50)
    assert not bar.met({"z1_ratio": 0.1, "diverged_trial": None}, 60, 60)  # max_abs_dV missing: not met
    assert bar.met({"z1_ratio": 0.1, "max_abs_dV": 0.5, "diverged_trial": None}, 60, 60)


# --- scenario overrides and stores -------------------------------------------------------------------


def test_with_overrides_sets_drops_and_revalidates(small):
    small["controller"].update(G1=0.5, G4=0.5, G6=0.5, initial={})  # scalars: they follow the node count
    s = parse_scenario(small, "small.yaml")
    s.source = "small.yaml"
    t = s.with_overrides(
        {"plant.params.M_delta": 2.0, "controller.rbf.nodes": 5}, drop=("reference.ramp_tau",)
    )
    assert t.plant["params"]["M_delta"] == 2.0 and t.controller.nodes == 5 and t.reference.ramp_tau == 0.0
    assert len(t.controller.G1) == 5 and s.plant["params"]["M_delta"] == 1.36  # the original is unchanged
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
    assert run_campaign(s, store=MemoryStore(), resume=True).rows == on_disk.rows  # nothing to resume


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

SOURCES = sorted(
    p for d in ("ailc", "jsbsim_bridge", "benchmarks", "tests") for p in (REPO / d).rglob("*.py")
)


def _module(path: pathlib.Path) -> str:
    name = ".".join(path.relative_to(REPO).with_suffix("").parts)
    return name[:-9] if name.endswith(".__init__") else name


PACKAGES = ("ailc", "jsbsim_bridge")
MODULES = {_module(p): p for p in SOURCES if p.parts[len(REPO.parts)] in PACKAGES}


def _resolve(path: pathlib.Path, node) -> list[str]:
    """The dotted names an import statement ``node`` of file ``path`` takes something from (``from
    X import name``: X.name where that is a module of the project, else X)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    pkg = _module(path) if path.name == "__init__.py" else _module(path).rpartition(".")[0]
    base = pkg.split(".")[: len(pkg.split(".")) - node.level + 1] if node.level else []
    mod = ".".join(base + ([node.module] if node.module else []))
    return [f"{mod}.{a.name}" if f"{mod}.{a.name}" in MODULES else mod for a in node.names]


def _imports(path: pathlib.Path, top_level_only: bool = False) -> list[tuple[str, ast.stmt]]:
    """Every import of ``path``: (dotted name, statement), at module level, inside functions and
    under TYPE_CHECKING alike (``top_level_only``: the module-level statements alone)."""
    tree = ast.parse(path.read_text())
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    return [
        (name, node)
        for node in nodes
        if isinstance(node, (ast.Import, ast.ImportFrom))
        for name in _resolve(path, node)
    ]


def _edges(m: str) -> set[str]:
    """The project modules module ``m`` imports, counting every import: the module it takes from,
    and the packages whose ``__init__`` that runs (not a root package's unless it is the one taken
    from: a root's ``__init__`` is the facade, which defers what it offers)."""
    out = set()
    for name, _ in _imports(MODULES[m]):
        parts = name.split(".")
        for i in range(1, len(parts) + 1):
            q = ".".join(parts[:i])
            if q in MODULES and q != m and not m.startswith(q + ".") and (q not in PACKAGES or q == name):
                out.add(q)
    return out


GRAPH = {m: _edges(m) for m in MODULES}


def _reach(start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for d in GRAPH[todo.pop()]:
            if d not in seen:
                seen.add(d)
                todo.append(d)
    return seen


def test_no_import_cycle_counting_every_import():
    cycles = sorted(m for m in GRAPH if m in _reach(m))
    assert not cycles, f"modules on an import cycle: {cycles}"


#: the layers of ``ailc``, bottom up: each a folder of the package (``ls ailc/`` shows the house);
#: a module's layer is its folder's, the package's own modules (its front) stand above them all,
#: and the JSBSim plug-in stands with the plants
LAYERS = (
    "core",
    "kernels",
    "plants",
    "controllers",
    "scenario",
    "flying",
    "judging",
    "reports",
    "batch",
    "commands",
    "cli",
)
#: the modules allowed at the top of ``ailc/``: the front of the package and ``python -m ailc``
TOP = {"ailc", "ailc.__main__"}


def _layer(m: str) -> int:
    """The layer of module ``m``: its folder's place in :data:`LAYERS`."""
    parts = m.split(".")
    if parts[0] == "jsbsim_bridge":
        return LAYERS.index("plants")
    if m in TOP:
        return len(LAYERS)
    assert parts[1] in LAYERS, f"{m} sits in no layer folder (ailc/{parts[1]})"
    return LAYERS.index(parts[1])


def test_every_module_sits_in_a_layer_folder_and_few_at_the_top():
    top = sorted(
        m
        for m in MODULES
        if m.startswith("ailc") and m.count(".") <= 1 and m not in TOP and m.rpartition(".")[2] not in LAYERS
    )
    assert not top, f"modules at the top of ailc/ besides its front: {top}"
    folders = sorted(p.name for p in (REPO / "ailc").iterdir() if p.is_dir() and p.name != "__pycache__")
    assert set(folders) == {*LAYERS, "shipped"}, folders
    for m in MODULES:
        _layer(m)


def test_no_folder_imports_a_folder_above_it():
    """Every import (module level, in a function, under TYPE_CHECKING) goes to the module's own
    folder or a lower one (:data:`LAYERS`), read from the code."""
    up = sorted(
        f"{m} ({_layer(m)}) -> {d} ({_layer(d)})" for m in GRAPH for d in GRAPH[m] if _layer(d) > _layer(m)
    )
    assert not up, up


def test_the_contracts_reach_nothing_that_judges_reports_or_reads_a_scenario():
    for contract in (
        "ailc.plants.base",
        "ailc.controllers.base",
        "ailc.kernels.types",
        "ailc.core.findings",
        "ailc.plants.companion",
    ):
        bad = sorted(
            d
            for d in _reach(contract) | {contract}
            if d
            in {
                "ailc.judging.verdicts",
                "ailc.judging.advice",
                "ailc.flying.results",
                "ailc.scenario.file",
                "ailc.flying.campaign",
                "ailc.flying.store",
            }
            or d.startswith(("ailc.reports", "ailc.cli"))
        )
        assert not bad, (contract, bad)


def test_an_import_inside_a_function_says_what_it_defers():
    """An import inside a function is a deferral (of numba, scipy, Dask, jsbsim, or of what a
    command does not need to start) and says so: "deferred (WHAT)" in a comment on its line or in
    the comment and import lines just above it."""
    unmarked = []
    for m, path in MODULES.items():
        lines = path.read_text().splitlines()
        for fn in ast.walk(ast.parse(path.read_text())):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    i = node.lineno - 1
                    block = [lines[i]]
                    while i > 0 and re.match(r"^\s*(#|from |import )", lines[i - 1]):
                        i -= 1
                        block.append(lines[i])
                    if not any("deferred (" in line for line in block):
                        unmarked.append(f"{path.relative_to(REPO)}:{node.lineno}")
    assert not unmarked, unmarked


def test_ailc_never_imports_jsbsim_bridge_or_jsbsim():
    bad = [
        str(p.relative_to(REPO))
        for p in SOURCES
        if p.parts[len(REPO.parts)] == "ailc"
        if any(name.split(".")[0] in ("jsbsim_bridge", "jsbsim") for name, _ in _imports(p))
    ]
    assert not bad, bad


def test_no_line_longer_than_110_characters():
    long = [
        f"{p.relative_to(REPO)}:{i}"
        for p in SOURCES
        for i, line in enumerate(p.read_text().splitlines(), 1)
        if len(line) > 110
    ]
    assert not long, long


def test_no_function_over_70_statements_nor_over_40_without_its_reason():
    """A function is short: at most 40 statements (counted in the code's syntax tree, so that the
    formatter's line wrapping does not count); one over 40 says why in a comment starting
    "# Long:" right after its docstring, and none is over 70."""
    long = []
    for p in SOURCES:
        if p.parts[len(REPO.parts)] == "tests":
            continue
        lines = p.read_text().splitlines()
        for node in ast.walk(ast.parse("\n".join(lines))):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            n = sum(isinstance(x, ast.stmt) for x in ast.walk(node)) - 1
            if n <= 40:
                continue
            head = lines[node.lineno - 1 : node.body[min(1, len(node.body) - 1)].end_lineno + 1]
            if n > 70 or not any(line.strip().startswith("# Long:") for line in head):
                long.append(f"{p.relative_to(REPO)}:{node.lineno} {node.name} ({n} statements)")
    assert not long, long


def test_no_package_binds_a_name_of_one_of_its_modules():
    """A package's own names never shadow its modules: ``ailc.commands.explain.explain`` is the
    function, so no module of that package may be called ``explain`` (``import
    ailc.commands.explain.explain as m`` would give the function, as the facade's swapped module
    class once did for ``ailc.sweep``)."""
    clashes = []
    for m, path in MODULES.items():
        if path.name != "__init__.py":
            continue
        subs = {p.stem for p in path.parent.glob("*.py") if p.stem != "__init__"}
        subs |= {p.name for p in path.parent.iterdir() if (p / "__init__.py").is_file()}
        bound = set()
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, (ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef)):
                bound.add(node.name)
            elif isinstance(node, ast.ImportFrom):
                bound |= {a.asname or a.name for a in node.names if f"{m}.{a.name}" not in MODULES}
            elif isinstance(node, ast.Assign):
                bound |= {t.id for t in node.targets if isinstance(t, ast.Name)}
        clashes += [f"{m}.{name}" for name in sorted(bound & subs)]
    assert not clashes, f"a package's name shadows its module: {clashes}"
