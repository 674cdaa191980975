"""Open-loop drive schedules: the CSV form, the excitation, the tracker's OPEN_LOOP mode; no ROS."""

from pathlib import Path

import numpy as np
import pytest

from maarco_control.input_schedule import Excitation, InputSchedule, InputScheduleError, excitation, read_csv
from maarco_control.tracker import Mode, Tracker
from maarco_sim.model import VehicleModel
from maarco_twin.scenarios import get_scenario
from maarco_twin.scenarios.files import ScenarioFileError, read_scenario

LIMITS = VehicleModel().coeff


def test_a_csv_round_trips_exactly_and_holds_each_row_until_the_next(tmp_path: Path) -> None:
    schedule = InputSchedule(
        np.array([0.0, 0.1, 0.3]), np.array([[1.0, 2.0, 0.1, -0.1], [0.5, 0.5, 0, 0], [0, 0, 0, 0]])
    )
    path = tmp_path / "u.csv"
    schedule.write_csv(path)
    back = read_csv(path)
    np.testing.assert_array_equal(back.times, schedule.times)
    np.testing.assert_array_equal(back.commands, schedule.commands)
    assert back.command_at(-0.01) == [0.0] * 4
    assert back.command_at(0.05) == [1.0, 2.0, 0.1, -0.1]
    assert back.command_at(0.1 - 1e-12) == [0.5, 0.5, 0.0, 0.0]  # due within the tolerance: applies
    assert back.duration == 0.3


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("t,a,b,c,d\n0,1,1,1,1\n", "u.csv:1: the header must be time,T_L,T_R,b_L,b_R"),
        ("time,T_L,T_R,b_L,b_R\n0,1,1,1\n", "u.csv:2: expected 5 values"),
        ("time,T_L,T_R,b_L,b_R\n0,1,x,1,1\n", "u.csv:2: not a number"),
        ("time,T_L,T_R,b_L,b_R\n0,1,nan,1,1\n", "u.csv:2: values must be finite"),
        ("time,T_L,T_R,b_L,b_R\n1,0,0,0,0\n0.5,0,0,0,0\n", "u.csv:3: time 0.5 s is before the previous row's"),
        ("time,T_L,T_R,b_L,b_R\n", "no rows after the header"),
    ],
)
def test_a_bad_schedule_file_names_the_line(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "u.csv"
    path.write_text(text)
    with pytest.raises(InputScheduleError, match=message):
        read_csv(path)


def test_a_missing_schedule_file_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(InputScheduleError, match="cannot read input schedule"):
        read_csv(tmp_path / "none.csv")


def test_the_excitation_is_seeded_within_the_limits_and_moves_all_four_motions() -> None:
    a = excitation(Excitation(), LIMITS.thrust_max, LIMITS.ballast_max)
    b = excitation(Excitation(), LIMITS.thrust_max, LIMITS.ballast_max)
    np.testing.assert_array_equal(a.commands, b.commands)
    assert a.duration == 60.0 and len(a.times) == 3001
    t_l, t_r, b_l, b_r = a.commands.T
    for motion in (t_l + t_r, t_r - t_l, b_l + b_r, b_l - b_r):
        assert motion.std() > 0.02 and motion.min() < 0.0 < motion.max()
    assert (
        np.abs(a.commands[:, :2]).max() <= LIMITS.thrust_max and np.abs(a.commands[:, 2:]).max() <= LIMITS.ballast_max
    )
    assert not np.array_equal(excitation(Excitation(seed=2), 10.0, 4.9).commands, a.commands)


def test_the_tracker_plays_a_schedule_and_ignores_other_inputs() -> None:
    tracker = Tracker(VehicleModel())
    schedule = InputSchedule(np.array([0.0, 1.0]), np.array([[1.0, -1.0, 0.2, 0.1], [0.0, 0.0, 0.0, 0.0]]))
    tracker.play_schedule(schedule)
    tracker.command_wrench(0.0, np.ones(6))
    step = tracker.update(100.0, np.zeros(6), np.zeros(6))  # the schedule starts at the first update
    assert step.mode == Mode.OPEN_LOOP and step.u.tolist() == [1.0, -1.0, 0.2, 0.1]
    assert tracker.update(101.0, np.zeros(6), np.zeros(6)).u.tolist() == [0.0] * 4


def test_the_excite_scenario_is_open_loop_and_a_scenario_needs_waypoints_or_inputs() -> None:
    excite = get_scenario("excite")
    assert excite.inputs is not None and excite.duration == 60.0
    with pytest.raises(ScenarioFileError, match=r"give waypoints .* or inputs"):
        read_scenario("name: x\n")
    with pytest.raises(ScenarioFileError, match=r"inputs.file.*cannot read input schedule"):
        read_scenario("name: x\ninputs: {file: /nonexistent.csv}\n")
