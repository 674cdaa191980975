"""The MAARCO twin orchestrator (the `maarco` command): scenarios, bags, replay and plots."""
