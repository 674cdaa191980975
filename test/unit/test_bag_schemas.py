"""The bag schemas' cache (no ROS): what it gives is what rosbags' type store gives, for every
recorded type; it is read back in a fresh process; a corrupt cache is made again."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from maarco_bringup_scripts import bag_schemas
from maarco_bringup_scripts.orchestrator import RECORDED_TOPICS
from maarco_bringup_scripts.typestore import typestore


@pytest.fixture
def cache_home(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(bag_schemas, "_SCHEMAS", {})
    return tmp_path


def test_the_cached_schemas_are_the_type_stores(cache_home: Path) -> None:
    store = typestore()
    for msgtype in sorted(set(RECORDED_TOPICS.values())):
        got = bag_schemas.schema(msgtype)
        assert got.msgdef == store.generate_msgdef(msgtype, ros_version=2)[0]
        assert got.rihs01 == store.hash_rihs01(msgtype)
    assert bag_schemas.schema("nav_msgs/msg/Odometry").first_field == "std_msgs/msg/Header"
    assert bag_schemas.schema("tf2_msgs/msg/TFMessage").first_field != "std_msgs/msg/Header"
    (cache,) = (cache_home / "maarco").glob("bag-schemas-*.json")
    assert set(json.loads(cache.read_text())) == set(RECORDED_TOPICS.values())


def test_a_fresh_process_reads_the_cache_without_building_the_type_store(cache_home: Path) -> None:
    bag_schemas.schema("maarco_msgs/msg/DriveState")
    probe = (
        "import sys; from maarco_bringup_scripts.bag_schemas import schema; "
        "schema('maarco_msgs/msg/DriveState'); print('rosbags.typesys.stores.ros2_jazzy' in sys.modules)"
    )
    env = {"XDG_CACHE_HOME": str(cache_home), "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_a_corrupt_cache_is_made_again(cache_home: Path) -> None:
    bag_schemas.schema("nav_msgs/msg/Odometry")
    (cache,) = (cache_home / "maarco").glob("bag-schemas-*.json")
    cache.write_text("{not json")
    bag_schemas._SCHEMAS.clear()
    assert bag_schemas.schema("nav_msgs/msg/Odometry").rihs01 == typestore().hash_rihs01("nav_msgs/msg/Odometry")
    assert "nav_msgs/msg/Odometry" in json.loads(cache.read_text())
