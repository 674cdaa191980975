"""ament_python package maarco_bringup_scripts: the maarco command (processes, bags, plots) and the
ROS-free harness it runs, maarco_twin (scenarios, closed loop, batch, sweeps, replay, identification)."""

from setuptools import find_packages, setup

PACKAGE = "maarco_bringup_scripts"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["fastdds_discovery.xml"], "maarco_twin.scenarios.library": ["*.yaml", "worlds/*.yaml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs pytest
    zip_safe=False,  # the scenario library is read from files beside its module
    maintainer="MAARCO digital twin maintainers",
    maintainer_email="maintainers@maarco-sim.org",
    description="Orchestrator, scenarios, bag tools and plots of the MAARCO twin.",
    license="Apache-2.0",
    entry_points={"console_scripts": ["maarco = maarco_bringup_scripts.cli:main"]},
)
