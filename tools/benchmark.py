"""Benchmarks of the twin (run with `make bench`): prints its figures, asserts nothing.

- the libraries (no ROS): microseconds per acceleration(), per RK4 step, per controller update,
  and simulated seconds per wall second of the bare integrator with a 5 ms step;
- the integrator step: how far RK4 at 2.5-20 ms strays from RK4 at 1 ms (why the step is 5 ms);
- the baseline of this machine in this run: a bare rclpy ping-pong between two processes;
- every scenario through the real nodes in lockstep over DDS with recording, and headless (best
  and median of `--repeats` runs): wall time, real-time factor and (lockstep) the wall time of
  one lockstep step (simulator -> controller -> simulator, the recorder taking every message),
  also as a ratio to the ping-pong round trip; and headless with a 10 ms integrator step;
- headless with the real vehicle's model (`realistic`: water ballast, the surface, screws) against
  the paper's, and with a drive fault;
- `maarco replay` of a 57 s bag: reading it and simulating it open loop;
- realtime mode: sim seconds per wall second and the odometry's wall intervals (median, jitter,
  worst), with every topic on and, as the baseline in the same run, without the sensors and /tf.
`--libraries` runs the first two parts only.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from pingpong import round_trip_ms  # tools/, beside this script
from realtime_pacing import pacing  # tools/, beside this script

from maarco_bringup_scripts.headless import run_headless
from maarco_bringup_scripts.orchestrator import RunTiming, TwinConfig, run
from maarco_control.tracker import Tracker
from maarco_sim.model import Integrator, VehicleModel, VehicleState
from maarco_sim.sim_config import SimConfig
from maarco_twin.closed_loop import run_closed_loop, scenario_configs, scenario_reference
from maarco_twin.scenarios import get_scenario, paper_scenarios


def per_call_us(function: Callable[[], object], calls: int = 20000) -> float:
    """Best of five: microseconds per call."""
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(calls):
            function()
        best = min(best, (time.perf_counter() - start) / calls * 1e6)
    return best


def libraries() -> None:
    model = VehicleModel()
    eta = np.array([0.1, -0.2, -0.5, 0.05, 0.02, 0.3])
    nu = np.array([0.1, 0.01, -0.02, 0.01, 0.0, 0.05])
    u = np.array([0.5, 0.4, 0.1, 0.1])
    integrator = Integrator(model, dt=0.005)
    x, u_list = VehicleState.from_pose(eta, nu).as_list(), u.tolist()
    tracker = Tracker(VehicleModel())
    tracker.set_reference(scenario_reference(get_scenario("sink-yaw-surge"), start_time=0.0))
    print("libraries (no ROS)")
    print(f"  acceleration()                  {per_call_us(lambda: model.acceleration(eta, nu, u)):8.2f} us/call")
    print(f"  RK4 step, dt = 5 ms             {per_call_us(lambda: integrator.step_list(x, u_list)):8.2f} us/step")
    steps = 20000
    start = time.perf_counter()
    state = x
    for _ in range(steps):
        state = integrator.step_list(state, u_list)
    print(f"  bare integrator, 5 ms step      {steps * 0.005 / (time.perf_counter() - start):8.0f} sim s/wall s")
    update_us = per_call_us(lambda: tracker.update(20.0, eta, nu), 5000)
    print(f"  controller update               {update_us:8.2f} us (reference + law + allocation)")


def integrator_accuracy() -> None:
    """Why the integrator step is 5 ms: the state's largest difference from a 1 ms reference."""
    print("integrator step (RK4): largest state difference from dt = 1 ms")
    print(f"  {'dt':>8}{'sink-yaw-surge, closed loop':>30}{'10 s at full thrust and ballast':>34}")
    model = VehicleModel()
    c = model.coeff
    u = [c.thrust_max, -0.5 * c.thrust_max, c.ballast_max, -c.ballast_max]  # spins at about 7 rad/s
    closed, open_loop = {}, {}
    for dt in (0.001, 0.0025, 0.005, 0.01, 0.02):
        scenario = get_scenario("sink-yaw-surge")
        sim, controller = scenario_configs(scenario, sim={"integrator_dt": dt})
        log = run_closed_loop(scenario, sim, controller)
        closed[dt] = np.array([state.as_list() for state in log.states])
        integrator = Integrator(model, dt)
        x = VehicleState.from_pose(np.array([0, 0, 0, 0.3, 0.2, 0]), np.zeros(6)).as_list()
        for _ in range(round(10.0 / dt)):
            x = integrator.step_list(x, u)
        open_loop[dt] = np.array(x)
    for dt in (0.0025, 0.005, 0.01, 0.02):
        closed_error = np.abs(closed[dt] - closed[0.001]).max()
        open_error = np.abs(open_loop[dt] - open_loop[0.001]).max()
        print(f"  {dt * 1e3:>5.1f} ms{closed_error:>30.1e}{open_error:>34.1e}")


def path_ingest() -> None:
    """What the controller's worker spends on a Path: decoding its bytes and building the spline,
    against rclpy's conversion of the message (what the control loop used to pay)."""
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path
    from rclpy.serialization import deserialize_message, serialize_message

    from maarco_control.conversions import reference_from_path_bytes

    print("path ingest (the controller's worker thread; rclpy's message conversion for comparison)")
    print(f"  {'poses':>8}{'decode + spline':>17}{'rclpy deserialize':>19}")
    for count in (1_000, 10_000, 100_000):
        path = Path()
        path.header.frame_id = "odom"
        for k in range(count):
            pose = PoseStamped()
            pose.header.frame_id = "odom"
            pose.header.stamp.sec, pose.header.stamp.nanosec = divmod(1_000_000_000 + 1_000_000 * k, 10**9)
            pose.pose.position.x, pose.pose.orientation.w = 1e-4 * k, 1.0
            path.poses.append(pose)
        data = serialize_message(path)
        start = time.perf_counter()
        reference_from_path_bytes(data)
        ours = time.perf_counter() - start
        start = time.perf_counter()
        deserialize_message(data, Path)
        theirs = time.perf_counter() - start
        print(f"  {count:>8}{ours * 1e3:>14.1f} ms{theirs * 1e3:>16.1f} ms")


def wall_times(run_once: Callable[[TwinConfig], RunTiming], config: TwinConfig, repeats: int) -> list[float]:
    """The scenario loop's wall times [s] of `repeats` runs, each to its own bag, fastest first."""
    assert config.bag is not None
    runs = (
        run_once(dataclasses.replace(config, bag=config.bag.with_name(f"{config.bag.name}-{k}")))
        for k in range(repeats)
    )
    return sorted(timing.loop_s for timing in runs)


def scenarios(repeats: int) -> None:
    baseline_ms = round_trip_ms()
    print(f"baseline: a bare rclpy ping-pong of Odometry between two processes, {baseline_ms:.3f} ms per round trip")
    print(f"scenarios, recorded to mcap bags (best and median of {repeats} runs each)")
    print(f"  {'scenario':<18}{'lockstep wall':>14}{'RTF best':>10}{'median':>8}{'step':>9}{'/ping-pong':>11}"
          f"{'headless wall':>15}{'RTF best':>10}{'median':>8}")  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="maarco-bench-") as tmp:
        for name, scenario in paper_scenarios().items():
            lockstep = wall_times(run, TwinConfig(Path(tmp) / f"{name}-dds", scenario), repeats)
            headless = wall_times(run_headless, TwinConfig(Path(tmp) / f"{name}-headless", scenario), repeats)
            step_ms = lockstep[0] / round(scenario.duration * 50) * 1e3
            print(f"  {name:<18}{lockstep[0]:>12.2f} s{scenario.duration / lockstep[0]:>9.1f}x"
                  f"{scenario.duration / statistics.median(lockstep):>7.1f}x"
                  f"{step_ms:>6.2f} ms{step_ms / baseline_ms:>10.2f}x"
                  f"{headless[0]:>13.2f} s{scenario.duration / headless[0]:>9.0f}x"
                  f"{scenario.duration / statistics.median(headless):>7.0f}x")  # fmt: skip
        params = Path(tmp) / "dt10.yaml"
        params.write_text("/**:\n  ros__parameters:\n    integrator_dt: 0.01\n")
        scenario = get_scenario("sink-yaw-surge")
        walls = wall_times(run_headless, TwinConfig(Path(tmp) / "dt10", scenario, params_file=params), repeats)
        print(f"  headless sink-yaw-surge with integrator_dt = 10 ms: {scenario.duration / walls[0]:.0f}x best, "
              f"{scenario.duration / statistics.median(walls):.0f}x median")  # fmt: skip


def realistic(repeats: int) -> None:
    """The real vehicle's model headless against the paper's in the same run (docs/realism.md)."""
    print(f"headless, the real vehicle's model against the paper's (best and median of {repeats} runs)")
    with tempfile.TemporaryDirectory(prefix="maarco-bench-") as tmp:
        rows = (
            ("sink-yaw-surge", "default"),
            ("drive-fault", "default"),
            ("sink-yaw-surge", "realistic"),
            ("dive-and-surface", "realistic"),
        )
        for name, preset in rows:
            scenario = get_scenario(name)
            config = TwinConfig(Path(tmp) / f"{name}-{preset}", scenario, preset=preset)  # type: ignore[arg-type]
            walls = wall_times(run_headless, config, repeats)
            print(f"  {name:<18}{preset:<11}{scenario.duration / walls[0]:>7.1f}x best"
                  f"{scenario.duration / statistics.median(walls):>7.1f}x median")  # fmt: skip


IDENTIFIED = {
    "X_uu": -3.35,
    "Z_ww": -37.5,
    "K_pp": -1.0,
    "N_rr": -0.03,
    "X_udot": -1.1,
    "Z_wdot": -4.3,
    "K_pdot": -0.26,
}


def twin_loop() -> None:
    """The twin loop on one 60 s excite bag of a plant with other coefficients: `maarco replay` of
    it (reading, simulating), and `maarco identify` of 8 coefficients (these 7 and z_b) from its
    odometry and from its sensors."""
    from maarco_bringup_scripts.bag_reader import read_run
    from maarco_bringup_scripts.identify import recording_from_odometry, recording_from_sensors
    from maarco_sim.model import VehicleParams
    from maarco_twin.identification import identify, parameter_values
    from maarco_twin.replay import replay

    names = [*IDENTIFIED, "z_b"]
    truth = VehicleParams(z_b=0.015, coefficients=IDENTIFIED)
    with tempfile.TemporaryDirectory(prefix="maarco-bench-") as tmp:
        params = Path(tmp) / "truth.yaml"
        lines = "".join(f"      {k}: {v}\n" for k, v in IDENTIFIED.items())
        params.write_text(f"/**/sim_node:\n  ros__parameters:\n    z_b: 0.015\n    coefficients:\n{lines}")
        bag = Path(tmp) / "excite"
        run_headless(TwinConfig(bag, get_scenario("excite"), params_file=params))
        started = time.perf_counter()
        series = read_run(bag)
        read_s = time.perf_counter() - started
        started = time.perf_counter()
        replay(VehicleModel(truth), series.odom_t, series.eta, series.nu, series.drive_t, series.applied)
        replay_s = time.perf_counter() - started
        print(f"replay of a 60 s excite bag: read {read_s:.2f} s, simulate {replay_s:.2f} s")
        for source, read in (("odometry", recording_from_odometry), ("sensors", recording_from_sensors)):
            started = time.perf_counter()
            result = identify([read(bag)], names, VehicleParams())
            elapsed = time.perf_counter() - started
            errors = [
                abs(result.estimates[n] / t - 1.0) for n, t in zip(names, parameter_values(truth, names), strict=True)
            ]
            print(
                f"identify 8 coefficients from a 60 s excite bag ({source}): {elapsed:.1f} s, "
                f"{result.evaluations} residual evaluations, largest error {100 * max(errors):.2g} %"
            )


def sweeps(sizes: tuple[int, ...] = (1, 100, 1000, 10000)) -> None:
    """The batch closed loop's throughput on sink-yaw-surge (default preset) at each size N, in
    vehicle-sim-seconds per wall second, on all cores (Numba's threads), then the realistic
    preset; and a 1,000-run `maarco sweep` end to end on 1 and on 2 local workers."""
    import numba

    from maarco_bringup_scripts.sweep import run_sweep
    from maarco_twin.batch import VehicleConfig, compile_kernels, run_batch
    from maarco_twin.sweep import read_spec, vehicle_config

    compile_kernels()
    scenario = get_scenario("sink-yaw-surge")
    print(f"batch closed loop, sink-yaw-surge (57 s), one process on {numba.get_num_threads()} threads")
    print(f"  {'N':>6}{'wall':>10}{'vehicle-sim-s / s':>20}")

    def timed(configs: list[VehicleConfig], note: str = "") -> None:
        started = time.perf_counter()
        run_batch(scenario, configs)
        wall = time.perf_counter() - started
        print(f"  {len(configs):>6}{wall:>9.1f}s{len(configs) * scenario.duration / wall:>20.0f}{note}")

    for n in sizes:
        timed([VehicleConfig()] * n, "   default preset")
    coarse = VehicleConfig(SimConfig(integrator_dt=0.02))
    timed([coarse] * 1000, "   default, integrator_dt = 20 ms (a spec's option)")
    realistic = vehicle_config({"run": 0, "scenario": scenario.name, "preset": "realistic"})
    timed([realistic] * 1000, "   realistic preset (water ballast, surface, screws)")
    spec = read_spec("name: bench\nscenario: sink-yaw-surge\nsamples: 1000\nseed: 1\nchunk: 250\nparameters:\n"
                     "  plant.c_dn: {uniform: [0.8, 1.6]}\n  k_gain: {loguniform: [3, 30]}\n")  # fmt: skip
    walls = {}
    for workers, threads in ((1, 1), (2, 1), (1, 2)):
        with tempfile.TemporaryDirectory(prefix="maarco-bench-") as tmp:
            started = time.perf_counter()
            run_sweep(spec, Path(tmp) / "sweep", workers=workers, threads=threads, progress=False)
            walls[workers, threads] = time.perf_counter() - started
        print(
            f"maarco sweep of 1,000 runs (4 chunks of 250), {workers} worker(s) of {threads} thread(s): "
            f"{walls[workers, threads]:.1f} s end to end, {1000 * scenario.duration / walls[workers, threads]:.0f} "
            "vehicle-sim-s / s"
        )
    print(f"  speed-up from 1 to 2 workers (a thread each): {walls[1, 1] / walls[2, 1]:.2f}x")


def realtime() -> None:
    print("realtime mode, 15 s of odometry timed as it arrives (sim_node + controller_node)")
    print(f"  {'topics':<34}{'sim s / wall s':>15}{'interval':>10}{'jitter':>9}{'worst':>9}")
    for surface, label in ((False, "without the sensors and /tf"), (True, "everything on")):
        result = pacing(surface)
        print(f"  {label:<34}{result.real_time_factor:>15.4f}{result.interval_ms:>7.2f} ms"
              f"{result.jitter_ms:>6.2f} ms{result.worst_ms:>6.1f} ms")  # fmt: skip


def ground() -> None:
    """The ground's cost (docs/terrain.md): one vehicle's compiled step driving on sandy loam, and the
    batch's step of N of them (the figures #26 sets: headless >= 50x real time, >= 2,000 vehicle-s/s
    at N = 1,000)."""
    import numba

    from maarco_sim.model import VehicleParams
    from maarco_sim.model.batch import BatchModel, CompiledVehicle
    from maarco_sim.model.batch_kernel import Col
    from maarco_sim.model.realism import RealismSettings
    from maarco_sim.model.screw_drives import ScrewSettings
    from maarco_sim.model.terrain import MATERIALS, GroundSettings
    from maarco_sim.model.water_ballast import SurfaceSettings

    land = VehicleModel(VehicleParams(drive_mount_z=-0.05))
    realism = RealismSettings(
        water_ballast=True,
        surface=SurfaceSettings(surface_z=-100.0),
        screws=ScrewSettings(),
        ground=GroundSettings(material=MATERIALS["sandy_loam"]),
    )
    vehicle = CompiledVehicle(land, realism)
    vehicle.set_rate_commands((2.0, 2.0))
    pose, still, u = np.array([0.0, 0.0, 0.0665, 0.0, 0.0, 0.0]), np.zeros(3), np.zeros(4)
    x = vehicle.initial_state(pose, np.zeros(6))
    for _ in range(400):  # set down and under way
        x = vehicle.step(x, u, 0.005, still)
    state = [x]

    def step() -> None:
        state[0] = vehicle.step(state[0], u, 0.005, still)

    print("the ground (sandy loam, driving at 2 rev/s)")
    print(f"  one vehicle's RK4 step, 5 ms    {per_call_us(step, 4000):8.2f} us/step (compiled, with the water's)")
    n, steps = 1000, 200
    batch = BatchModel([land] * n, [realism] * n)
    batch.table[:, Col.RATE_MODE : Col.RATE_MODE + 2] = 1.0
    batch.table[:, Col.RATE_COMMAND : Col.RATE_COMMAND + 2] = 2.0
    states = batch.initial_state(np.tile(pose, (n, 1)), np.zeros((n, 6)))
    commands = np.zeros((4, n))
    for _ in range(50):
        states = batch.step(states, commands, 0.005)
    start = time.perf_counter()
    for _ in range(steps):
        states = batch.step(states, commands, 0.005)
    rate = n * steps * 0.005 / (time.perf_counter() - start)
    print(f"  batch step, N = {n}, {numba.get_num_threads()} threads {rate:8.0f} vehicle-s/s")
    from maarco_twin.batch import run_batch
    from maarco_twin.sweep import vehicle_config

    snow = get_scenario("snow-traverse")
    configs = [vehicle_config({"run": k, "scenario": snow.name, "tow_force": 0.01 * k}) for k in range(n)]
    run_batch(snow.cut(1.0), configs[:2])  # (compiled or loaded)
    start = time.perf_counter()
    run_batch(snow, configs)
    rate = n * snow.duration / (time.perf_counter() - start)
    print(f"  closed loop (the land law), snow-traverse ({snow.duration:.0f} s), N = {n} {rate:8.0f} vehicle-s/s")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--libraries", action="store_true", help="only the library figures (no ROS)")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each scenario (default 3)")
    args = parser.parse_args(argv)
    libraries()
    integrator_accuracy()
    path_ingest()
    ground()
    if not args.libraries:
        scenarios(args.repeats)
        realistic(args.repeats)
        twin_loop()
        sweeps()
        realtime()
    return 0


if __name__ == "__main__":
    sys.exit(main())
