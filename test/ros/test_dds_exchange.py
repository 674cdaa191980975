"""Two separate processes exchange maarco_msgs/DriveCommand over Fast DDS, values intact."""

import json

from support import run_python


def test_drive_commands_cross_processes_intact(ros_env: dict[str, str]) -> None:
    count = 200
    listener = run_python("drive_command_listener.py", str(count), env=ros_env)
    talker = run_python("drive_command_talker.py", str(count), env=ros_env)
    _talker_out, talker_err = talker.communicate(timeout=60)
    listener_out, listener_err = listener.communicate(timeout=60)
    assert talker.returncode == 0, talker_err
    assert listener.returncode == 0, listener_err
    received = [json.loads(line) for line in listener_out.splitlines()]
    assert len(received) == count
    for i, message in enumerate(received):
        assert message["sec"] == i
        assert message["frame"] == "base_link"
        assert message["values"] == [0.5 * i, -0.25 * i, 1e-3 * i, -1e-6 * i]
