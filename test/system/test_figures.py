"""The run's figures as a user reads them (a headless drive-fault run, cut after its fault): round-
off drawn flat, the fault's time and the water surface marked, the divergence envelope, the path's
start and end, and every label inside the picture."""

import subprocess
import sys

import pytest

from maarco_bringup_scripts.bag_reader import read_run
from maarco_bringup_scripts.plot import POSE_SPAN, figures
from maarco_twin.scoring import RunSeries


@pytest.fixture(scope="module")
def fault_run(tmp_path_factory: pytest.TempPathFactory) -> RunSeries:
    bag = tmp_path_factory.mktemp("figures") / "drive-fault"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "maarco_bringup_scripts.cli",
            "run",
            "drive-fault",
            "--until",
            "40",
            "--headless",
            "--no-plots",
            "--bag",
            str(bag),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    return read_run(bag)


def test_the_fault_is_marked_at_its_time_on_every_time_axis(fault_run: RunSeries) -> None:
    built = figures(fault_run, "drive-fault", (10.0, 4.95))
    assert fault_run.fault_times().tolist() == pytest.approx([31.02])  # 30 s in: it acts from the next step
    for name in ("pose", "errors", "velocities", "drives"):
        for axis in built[name].axes:
            marks = [line for line in axis.get_lines() if line.get_label() == "drive fault"]
            assert len(marks) == 1 and marks[0].get_xdata()[0] == pytest.approx(30.02), name
            legend = axis.get_legend()
            assert legend is not None and "drive fault" in [text.get_text() for text in legend.get_texts()]


def test_round_off_is_drawn_flat_and_the_surface_is_shown(fault_run: RunSeries) -> None:
    built = figures(fault_run, "drive-fault", (10.0, 4.95), surface_z=0.5)
    by_label = {axis.get_ylabel(): axis for axis in built["pose"].axes}
    roll = by_label["roll φ [rad]"]
    assert abs(fault_run.eta[:, 3]).max() < 1e-12  # round-off only
    low, high = roll.get_ylim()
    assert high - low >= 2 * POSE_SPAN  # not autoscaled into a curve that looks like motion
    depth = by_label["z (up) [m]"]
    (surface,) = [line for line in depth.get_lines() if line.get_label() == "water surface"]
    assert surface.get_ydata()[0] == 0.5


def test_the_envelope_the_path_ends_and_labels_inside_the_picture(fault_run: RunSeries) -> None:
    built = figures(fault_run, "drive-fault", (10.0, 4.95))
    errors = built["errors"]
    labels = {str(line.get_label()) for axis in errors.axes for line in axis.get_lines()}
    notes = [text.get_text() for axis in errors.axes for text in axis.texts]
    assert "envelope 0.1 m" in labels or "envelope 0.1 m (off scale)" in notes
    assert "heading envelope 0.1 rad" in labels or "heading envelope 0.1 rad (off scale)" in notes
    (axis3d,) = built["path3d"].axes
    assert {"start", "end"} <= {str(c.get_label()) for c in axis3d.collections}
    for name, fig in built.items():
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
        for axis in fig.axes:
            box = axis.yaxis.label.get_window_extent(renderer)
            assert box.x0 >= 0 and box.x1 <= fig.bbox.width, (name, axis.get_ylabel())
