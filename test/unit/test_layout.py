"""The layout holds: the packages depend one way (README, Layout), no two modules import each
other (not even lazily, in a function or for type checking), and the libraries import no ROS."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PACKAGES = {
    "maarco_ros": REPO / "maarco_sim" / "maarco_ros",
    "maarco_sim": REPO / "maarco_sim" / "maarco_sim",
    "maarco_control": REPO / "maarco_control" / "maarco_control",
    "maarco_twin": REPO / "maarco_bringup_scripts" / "maarco_twin",
    "maarco_bringup_scripts": REPO / "maarco_bringup_scripts" / "maarco_bringup_scripts",
}
ALLOWED = {  # each package's project imports: the dependency graph, bottom up
    "maarco_ros": set(),
    "maarco_sim": {"maarco_ros", "maarco_msgs"},
    "maarco_control": {"maarco_sim", "maarco_ros", "maarco_msgs"},
    "maarco_twin": {"maarco_control", "maarco_sim", "maarco_ros"},
    "maarco_bringup_scripts": {"maarco_twin", "maarco_control", "maarco_sim", "maarco_ros", "maarco_msgs"},
}
ROS_FREE = [  # what a notebook imports: no rclpy comes with them
    "maarco_sim.model",
    "maarco_sim.simulator",
    "maarco_sim.sensors",
    "maarco_sim.stepping",
    "maarco_control.tracker",
    "maarco_control.law",
    "maarco_control.parameters",
    "maarco_twin.scenarios",
    "maarco_twin.closed_loop",
    "maarco_twin.scoring",
    "maarco_twin.batch",
    "maarco_twin.sweep",
    "maarco_twin.replay",
    "maarco_twin.identification",
]
# ... and what `maarco run` and `maarco up` hold while the nodes run: the orchestrator is no ROS
# participant (its rclpy was about 65 MB of a run's memory; docs/benchmarks.md)
ROS_FREE_ORCHESTRATOR = [
    "maarco_bringup_scripts.cli.run",
    "maarco_bringup_scripts.cli.up",
    "maarco_bringup_scripts.orchestrator",
]


def _module_name(package: str, file: Path) -> str:
    parts = file.relative_to(PACKAGES[package]).with_suffix("").parts
    return ".".join((package, *parts[:-1]) if parts[-1] == "__init__" else (package, *parts))


def _imports(file: Path) -> set[str]:
    """The project modules a file imports, anywhere in it (in functions, for type checking too)."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(file.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return {n for n in names if n.startswith("maarco_")}


def _graph() -> dict[str, set[str]]:
    modules = {_module_name(p, f): f for p, root in PACKAGES.items() for f in root.rglob("*.py")}
    return {name: {m for m in _imports(file) if m in modules and m != name} for name, file in modules.items()}


def test_the_packages_depend_one_way() -> None:
    for package, root in PACKAGES.items():
        for file in root.rglob("*.py"):
            used = {name.split(".")[0] for name in _imports(file)} - {package}
            assert used <= ALLOWED[package], f"{file.relative_to(REPO)} imports {sorted(used - ALLOWED[package])}"


def test_no_import_circle() -> None:
    graph = _graph()
    done: set[str] = set()

    def visit(module: str, path: tuple[str, ...]) -> None:
        if module in path:
            raise AssertionError("import circle: " + " -> ".join((*path[path.index(module) :], module)))
        if module in done:
            return
        for imported in graph[module]:
            visit(imported, (*path, module))
        done.add(module)

    for module in graph:
        visit(module, ())


@pytest.mark.timeout(60)  # a fresh interpreter importing numpy, scipy and Numba: 2-3 s here, over 5 s on a loaded CI
def test_the_libraries_and_the_orchestrator_import_no_ros() -> None:
    modules = [*ROS_FREE, *ROS_FREE_ORCHESTRATOR]
    code = f"import importlib, sys\nfor m in {modules!r}: importlib.import_module(m)\nprint('rclpy' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "False"


def test_the_process_that_runs_the_nodes_imports_neither_ros_nor_numpy() -> None:
    """`maarco run` execs into the supervisor for the run itself: numpy (15 MB) stays out of it."""
    code = "import sys, maarco_bringup_scripts.supervised_run\nprint(sorted({'rclpy', 'numpy'} & set(sys.modules)))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"
