"""The playback clock of `maarco view BAG` (bag_view.PlaybackClock): pacing, pause, speed, seek, end."""

import pytest

from maarco_bringup_scripts.bag_view import PlaybackClock


def test_it_waits_paused_then_follows_the_wall_clock_times_its_speed() -> None:
    clock = PlaybackClock(10_000_000_000, 20_000_000_000)
    assert not clock.playing and clock.now_ns(wall=1e6) == 10_000_000_000  # paused until a viewer subscribes
    clock.control(True, 2.0, None, wall=100.0)
    assert clock.now_ns(wall=101.0) == 12_000_000_000
    clock.control(False, 2.0, None, wall=101.5)  # paused: time stands
    assert clock.now_ns(wall=200.0) == 13_000_000_000 and not clock.ended
    clock.control(True, 0.5, None, wall=200.0)
    assert clock.now_ns(wall=202.0) == 14_000_000_000


def test_a_seek_moves_it_within_the_bag_and_is_reported_once() -> None:
    clock = PlaybackClock(0, 5_000_000_000)
    clock.control(True, 1.0, 3_000_000_000, wall=10.0)
    assert clock.take_seek() == 3_000_000_000 and clock.take_seek() is None
    assert clock.now_ns(wall=11.0) == 4_000_000_000
    assert clock.now_ns(wall=100.0) == 5_000_000_000  # held at the end
    clock.control(False, 1.0, -7, wall=100.0)
    assert clock.now_ns() == 0  # a seek before the start goes to the start
    with pytest.raises(ValueError, match="speed must be > 0"):
        clock.control(True, 0.0, None)
