"""ament_python package puma_bringup: pip-installable, colcon-buildable in ROS Jazzy."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "puma_bringup"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: []},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
        (f"share/{PACKAGE}/launch", glob("launch/*.py")),
        (f"share/{PACKAGE}/foxglove", glob("foxglove/*.json")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="puma560-ros team",
    maintainer_email="puma560-ros@example.org",
    description="Graph description, launcher, recorder and player of the PUMA 560 graph.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "puma_recorder = puma_bringup.nodes.recorder:main",
            "puma_player = puma_bringup.nodes.player:main",
        ]
    },
)
