"""ament_python package maarco_bringup_scripts: orchestrator, scenarios, bag tools, plots."""

from setuptools import find_packages, setup

PACKAGE = "maarco_bringup_scripts"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["fastdds_discovery.xml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs pytest
    zip_safe=True,
    maintainer="MAARCO digital twin maintainers",
    maintainer_email="maintainers@maarco-sim.org",
    description="Orchestrator, scenarios, bag tools and plots of the MAARCO twin.",
    license="Apache-2.0",
    entry_points={"console_scripts": ["maarco = maarco_bringup_scripts.cli:main"]},
)
