"""What the orchestrator says when a child dies: the line that says why (its exception, or an
rcutils ERROR), not its traceback flattened onto one line."""

from pathlib import Path

from maarco_bringup_scripts.processes import Children
from maarco_ros.signals import StopRequest

TRACEBACK = """[INFO] [1.0] [maarco.sim_node]: starting
Traceback (most recent call last):
  File "/x/sim_node.py", line 12, in <module>
    main()
    ^^^^^^
rclpy._rclpy_pybind11.RCLError: failed to initialize rcl: Couldn't parse params file
"""


def _children(tmp_path: Path, log: str) -> Children:
    (tmp_path / "sim_node.log").write_text(log)
    return Children({}, tmp_path, StopRequest(), console=None)


def test_the_exception_line_is_the_reason(tmp_path: Path) -> None:
    reason = _children(tmp_path, TRACEBACK).failure("sim_node")
    assert reason == "rclpy._rclpy_pybind11.RCLError: failed to initialize rcl: Couldn't parse params file"


def test_else_an_error_line_else_the_last_line(tmp_path: Path) -> None:
    error = "[ERROR] [2.0] [maarco.sim_node]: integrator_dt: -1 is invalid\n[INFO] [2.1] [rclpy]: shutdown\n"
    assert _children(tmp_path, error).failure("sim_node").startswith("[ERROR] [2.0] [maarco.sim_node]: integrator_dt")
    assert _children(tmp_path, "just this\n\n").failure("sim_node") == "just this"
    assert _children(tmp_path, "").failure("sim_node") == "no output"


def test_a_start_up_timeout_names_each_childs_last_line(tmp_path: Path) -> None:
    """Nothing died, yet the run did not start: the error says where each child got to."""
    import sys
    import time

    import pytest

    from maarco_bringup_scripts.processes import RunError

    children = Children({}, tmp_path, StopRequest(), console=None)
    waits = "import time; time.sleep(30)"
    children.start("sim_node", [sys.executable, "-c", f"print('[INFO] paused', flush=True); {waits}"])
    children.start("recorder", [sys.executable, "-c", waits])
    try:
        time.sleep(0.5)  # (the first child's line reaches its log)
        with pytest.raises(RunError) as error:
            children.wait_for(lambda: False, "the simulation did not start", time.monotonic() + 0.5)
    finally:
        children.stop_all()
    assert str(error.value) == (
        "the simulation did not start within the start-up timeout; sim_node: [INFO] paused; recorder: no output"
    )


def test_an_interrupted_child_gets_no_second_sigint_while_it_stops(tmp_path: Path) -> None:
    """`interrupt()` (every child) then `stop_all`: a child still tearing down after its SIGINT is
    waited for, not interrupted again (a second SIGINT would end a node's teardown halfway)."""
    import sys
    import time

    # exits 0 half a second after its first SIGINT, 3 at a second one
    script = (
        "import signal, sys, time\n"
        "state = {'stopping': False}\n"
        "def on_sigint(*_):\n"
        "    if state['stopping']:\n"
        "        sys.exit(3)\n"
        "    state['stopping'] = True\n"
        "signal.signal(signal.SIGINT, on_sigint)\n"
        "print('up', flush=True)\n"
        "while not state['stopping']:\n"
        "    time.sleep(0.01)\n"
        "print('stopping', flush=True)\n"
        "time.sleep(0.5)\n"
    )
    children = Children({}, tmp_path, StopRequest(), console=None)
    children.start("sim_node", [sys.executable, "-c", script])
    children.start("controller_node", [sys.executable, "-c", script])
    try:
        children.wait_for(lambda: "no output" not in children.last_lines(), "up", time.monotonic() + 10)
        children.interrupt()
        stopping = "sim_node: stopping; controller_node: stopping"
        children.wait_for(lambda: children.last_lines() == stopping, "stopping", time.monotonic() + 10)
    finally:
        children.stop_all()
    assert [process.returncode for process in children.processes.values()] == [0, 0]
