"""The water-ballast plant and the current (docs/realism.md) against REALISM's invariants, no ROS."""

import math

import numpy as np
import pytest

from maarco_sim.model import VehicleModel
from maarco_sim.model.current import Current, CurrentSettings
from maarco_sim.model.water_ballast import PumpSettings, WaterBallastModel

MODEL = VehicleModel()
PLANT = WaterBallastModel(MODEL, PumpSettings())
V_CYL = PLANT.v_cyl
FILLS = [np.array([a, b]) * V_CYL for a in (0.0, 0.2, 0.5, 0.9, 1.0) for b in (0.0, 0.5, 0.7, 1.0)]


@pytest.mark.parametrize("h", [0.02, 0.2])
def test_the_ou_current_has_its_mean_variance_and_autocorrelation_whatever_the_step(h: float) -> None:
    tau, sigma = 2.0, 0.05
    current = Current(CurrentSettings(mean=(0.1, 0.0, -0.02), sigma=(sigma, sigma, 0.0), time_constant=tau, seed=4))
    samples = np.array([current.step(h).copy() for _ in range(round(4000 * tau / h))])
    x = samples[:, 0]
    assert x.mean() == pytest.approx(0.1, abs=4 * sigma / math.sqrt(2000))
    assert x.std() == pytest.approx(sigma, rel=0.06)
    lag = round(tau / h)
    correlation = np.corrcoef(x[:-lag], x[lag:])[0, 1]
    assert correlation == pytest.approx(math.exp(-1.0), abs=0.05)
    assert np.all(samples[:, 2] == -0.02)  # no fluctuation on z: exactly the mean
