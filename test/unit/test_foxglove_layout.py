"""docs/foxglove/maarco-layout.json, the Foxglove layout the docs ship: every panel is placed, and
every topic and message path it names is one the twin records, so a rename cannot leave it empty."""

import json
import re
from pathlib import Path
from typing import Any

from maarco_bringup_scripts.orchestrator import RECORDED_TOPICS, STEERING_TOPICS
from maarco_ros import wire

LAYOUT = Path(__file__).resolve().parents[2] / "docs" / "foxglove" / "maarco-layout.json"


def _panels(node: Any) -> set[str]:
    return {node} if isinstance(node, str) else _panels(node["first"]) | _panels(node["second"])


def test_every_panel_is_placed_and_every_path_is_a_recorded_field() -> None:
    layout = json.loads(LAYOUT.read_text())
    panels = layout["configById"]
    assert _panels(layout["layout"]) == set(panels)
    three_d = panels["3D!maarco"]
    assert set(three_d["topics"]) <= set(RECORDED_TOPICS) and three_d["publish"]["poseTopic"] in STEERING_TOPICS
    paths = [p["value"] for panel in panels.values() for p in panel.get("paths", [])]
    assert len(paths) == 10
    for path in paths:
        topic, field, index = re.fullmatch(r"(/[\w/]+)\.(\w+)(?:\[(\d)\])?", path).groups()  # type: ignore[union-attr]
        fields = {f.path: f for f in wire.LAYOUTS[RECORDED_TOPICS[topic]]}
        assert field in fields, path
        assert (index is None) == (fields[field].length == 1), path
    assert panels["DiagnosticSummary!maarco"]["topicToRender"] in RECORDED_TOPICS
