"""MAARCO digital twin: the underwater dynamics (`maarco_sim.model`) and the simulator node."""
