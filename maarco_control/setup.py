"""ament_python package maarco_control: MAARCO tracking controller library and controller node."""

from setuptools import find_packages, setup

PACKAGE = "maarco_control"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", ["config/controller.yaml"]),
    ],
    install_requires=["setuptools"],
    extras_require={"test": ["pytest"]},  # colcon test runs pytest
    zip_safe=True,
    maintainer="MAARCO digital twin maintainers",
    maintainer_email="maintainers@maarco-sim.org",
    description="MAARCO tracking controller library and controller node.",
    license="Apache-2.0",
    entry_points={"console_scripts": ["controller_node = maarco_control.controller_node:main"]},
)
