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


def test_renice_lowers_every_thread_of_a_child(tmp_path: Path) -> None:
    """The recorder yields the CPU once a run has started: all its threads (its DDS threads too),
    not only the one Linux's setpriority on its PID would reach."""
    import os
    import sys
    import time

    threads = "import threading, time; [threading.Thread(target=time.sleep, args=(30,)).start() for _ in range(3)]"
    children = Children(dict(os.environ), tmp_path, StopRequest(), console=None)
    children.start("threaded", [sys.executable, "-c", f"{threads}; time.sleep(30)"])
    process = children.processes["threaded"]
    try:
        tasks = Path(f"/proc/{process.pid}/task")
        deadline = time.monotonic() + 10.0
        while len(list(tasks.glob("*"))) < 4 and time.monotonic() < deadline:
            time.sleep(0.05)
        children.renice("threaded", 19)
        nice = [int((task / "stat").read_text().rsplit(")", 1)[1].split()[16]) for task in tasks.glob("*")]
        assert len(nice) >= 4 and set(nice) == {19}
    finally:
        process.kill()
        process.wait()
