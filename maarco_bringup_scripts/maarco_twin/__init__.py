"""The MAARCO twin's experiment harness and analysis tools, ROS-free (docs/development.md, Layout).

- `scenarios`: the scenario type, its YAML files and the built-in library;
- `closed_loop`: a scenario through `Simulator` and `Tracker` in one process, no ROS;
- `scoring`: a run's tracking errors against its scenario, and the summary's figures;
- `batch`, `batch_kernel`: N closed loops at once, compiled (Numba), for sweeps;
- `sweep`: sweep specs, their samples and chunks;
- `replay`: a run's recorded inputs through the model, open loop, against its recorded state;
- `identification`: the model's coefficients from recorded runs.

It uses the plant (`maarco_sim`) and the controller (`maarco_control`) as libraries; neither
imports it. The `maarco` command (`maarco_bringup_scripts`) runs it against bags and nodes.
"""
