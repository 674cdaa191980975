"""The four packages as a native ROS 2 Jazzy workspace: built with colcon (from PyPI, pinned in
tools/colcon.lock, run with the venv's Python) on the venv as the underlay, installed where ROS tools
look for them, and working from the sourced install. `make native` runs it (CI does, after
`make test`)."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
VENV = Path(sys.prefix)
PACKAGES = ("maarco_msgs", "maarco_sim", "maarco_control", "maarco_bringup_scripts")
EXECUTABLES = {
    "maarco_sim": ("sim_node", "maarco-model"),
    "maarco_control": ("controller_node",),
    "maarco_bringup_scripts": ("maarco",),
}
SHARED_FILES = (
    "maarco_sim/share/maarco_sim/config/sim.yaml",
    "maarco_control/share/maarco_control/config/controller.yaml",
    "maarco_msgs/share/maarco_msgs/msg/DriveCommand.msg",
    *(f"{pkg}/share/{pkg}/package.xml" for pkg in PACKAGES),
)


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A workspace with the repository cloned into src/ as a user would, built with colcon."""
    ws = tmp_path_factory.mktemp("ws")
    source = ws / "src" / "maarco"
    for folder in (*PACKAGES, "test", "docs"):
        shutil.copytree(REPO / folder, source / folder, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    build = _colcon(
        ws,
        "build",
        "--event-handlers",
        "console_direct-",
        "--cmake-args",
        f"-DPython3_EXECUTABLE={VENV / 'bin' / 'python'}",
        "-DBUILD_TESTING=OFF",
    )
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    return ws


def _environment() -> dict[str, str]:
    """The venv as the underlay (what sourcing a ROS install does for its prefix)."""
    colcon_dir = subprocess.run([str(REPO / "tools" / "colcon.sh")], capture_output=True, text=True, check=True)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "COLCON_PREFIX_PATH")}
    env.update(
        AMENT_PREFIX_PATH=str(VENV),
        CMAKE_PREFIX_PATH=str(VENV),
        PATH=f"{VENV / 'bin'}:{env['PATH']}",
        PYTHONPATH=colcon_dir.stdout.strip(),
    )
    return env


def _colcon(ws: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = _environment()
    colcon = Path(env["PYTHONPATH"]) / "bin" / "colcon"
    return subprocess.run(
        [str(colcon), *args], cwd=ws, env=env, capture_output=True, text=True, timeout=1400, check=False
    )


def _sourced(ws: Path, command: str) -> subprocess.CompletedProcess[str]:
    """`command` in bash after `source install/setup.bash` (colcon's own PYTHONPATH left out)."""
    env = _environment()
    env.pop("PYTHONPATH")
    return subprocess.run(
        ["bash", "-c", f"source install/setup.bash && {command}"],
        cwd=ws,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


def test_executables_index_markers_and_shared_files_are_installed(workspace: Path) -> None:
    install = workspace / "install"
    for package, executables in EXECUTABLES.items():
        for executable in executables:
            assert (install / package / "lib" / package / executable).is_file(), (package, executable)
    for package in PACKAGES:
        assert (install / package / "share" / "ament_index" / "resource_index" / "packages" / package).is_file()
    for path in SHARED_FILES:
        assert (install / path).is_file(), path


def test_the_sourced_install_runs_the_twin(workspace: Path, tmp_path: Path) -> None:
    maarco = "install/maarco_bringup_scripts/lib/maarco_bringup_scripts/maarco"
    where = _sourced(workspace, 'python -c "import maarco_sim, maarco_msgs.msg; print(maarco_sim.__file__)"')
    assert where.returncode == 0 and str(workspace / "install") in where.stdout, where.stderr
    scenarios = _sourced(workspace, f"{maarco} scenarios")
    assert scenarios.returncode == 0 and "sink-yaw-surge" in scenarios.stdout, scenarios.stderr
    bag = tmp_path / "bag"
    run = _sourced(workspace, f"{maarco} run surge --headless --no-plots --bag {bag}")
    assert run.returncode == 0 and "position error" in run.stdout, run.stderr
    model = _sourced(workspace, "install/maarco_sim/lib/maarco_sim/maarco-model --preset paper")
    assert model.returncode == 0 and "z_b = 0.0 m" in model.stdout, model.stderr


# What `colcon test` runs: a smoke test that it finds the project's suite from the package and runs
# it from the install (the whole unit tier already ran in `make test`).
SMOKE = "test_model_coefficients or test_parameters or test_scenario_files"


def test_colcon_test_runs_the_projects_tests(workspace: Path) -> None:
    tested = _colcon(
        workspace,
        "test",
        "--packages-select",
        "maarco_bringup_scripts",
        "--event-handlers",
        "console_direct-",
        "--pytest-args",
        "-m",
        "unit",
        "-k",
        SMOKE,
        "-q",
    )
    assert tested.returncode == 0, tested.stdout[-3000:] + tested.stderr[-3000:]
    result = _colcon(workspace, "test-result", "--all")
    summary = re.search(r"Summary: (\d+) tests, (\d+) errors, (\d+) failures", result.stdout)
    assert summary is not None, result.stdout
    tests, errors, failures = (int(n) for n in summary.groups())
    assert tests >= 30 and errors == 0 and failures == 0, result.stdout
