"""The ROS plumbing every MAARCO node and the bringup share (the twin's `orca_shared`).

- `names`: namespace, topic and frame names;
- `qos`: every QoS profile the twin uses;
- `ros_time`: builtin_interfaces/Time <-> integer nanoseconds;
- `wire`: the per-step messages in serialized (CDR) form, with layouts checked against the .msg files;
- `runtime`: start-up, the spin loop (with its rclpy-version guard and fallback) and clean shutdown;
- `parameters`: declaring a node's parameter table with descriptors, ranges and checks.

`names`, `ros_time` and `wire` import no ROS; docs/runtime.md gives the reasons behind each choice.
"""
