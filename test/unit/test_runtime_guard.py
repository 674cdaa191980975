"""The guard of NodeSpinner's bet on rclpy internals (no DDS): it is used only on the rclpy it was
written against, and MAARCO_EXECUTOR=rclpy forces rclpy's own executor."""

import pytest


def test_the_lean_spinner_is_used_only_on_the_rclpy_it_was_written_for(monkeypatch: pytest.MonkeyPatch) -> None:
    from maarco_ros import runtime

    monkeypatch.delenv(runtime.EXECUTOR_ENV, raising=False)
    monkeypatch.setattr(runtime, "rclpy_version", lambda: runtime.LEAN_SPINNER_RCLPY[0])
    assert runtime.spinner_choice()[0] is runtime.NodeSpinner
    monkeypatch.setenv(runtime.EXECUTOR_ENV, "rclpy")
    assert runtime.spinner_choice()[0] is runtime.RclpySpinner
    monkeypatch.delenv(runtime.EXECUTOR_ENV)
    monkeypatch.setattr(runtime, "rclpy_version", lambda: "8.0.0")
    spinner, why = runtime.spinner_choice()
    assert spinner is runtime.RclpySpinner and "8.0.0" in why


def test_the_rclpy_version_is_its_distributions() -> None:
    """Read from the metadata folder's name, as importlib.metadata would give it."""
    import importlib.metadata

    from maarco_ros import runtime

    assert runtime.rclpy_version() == importlib.metadata.version("rclpy")
