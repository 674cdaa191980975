"""ament_python package maarco_sim: MAARCO underwater dynamics library and simulator node."""

from setuptools import find_packages, setup

PACKAGE = "maarco_sim"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", ["config/sim.yaml"]),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs pytest
    zip_safe=True,
    maintainer="MAARCO digital twin maintainers",
    maintainer_email="maintainers@maarco-sim.org",
    description="MAARCO underwater dynamics library and simulator node.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": ["sim_node = maarco_sim.sim_node:main", "maarco-model = maarco_sim.model.cli:main"]
    },
)
