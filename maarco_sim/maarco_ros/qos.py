"""Every QoS profile of the twin (docs/runtime.md, QoS, says why each is so)."""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Per-step topics, reliable. A publisher keeps up to 5000 messages (100 s of 50 Hz steps, longer
# than any scenario) for a reader that falls behind, such as a recorder given little CPU on a
# loaded machine, so a run's recording loses nothing; a reader's own queue can stay short.
PUBLISH = QoSProfile(depth=5000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)
SUBSCRIBE = QoSProfile(depth=50, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)

# Latched: reliable + transient-local, depth 1, on both sides (a late joiner gets the last sample).
LATCHED = QoSProfile(
    depth=1,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

# A recorder loses nothing of a burst: reliable KEEP_ALL.
RECORD = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)

# What a bag player offers for a recorded, non-latched topic.
PLAY = QoSProfile(depth=100, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)

# The controller's direct inputs (goal_pose, cmd_vel, cmd_wrench): best effort, so that they match
# any publisher, reliable (RViz, Foxglove, teleop_twist_keyboard) or best effort (sensor-style
# teleops); on one machine nothing is lost either way.
INPUT = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.BEST_EFFORT)
