"""ament_python package puma_bag: pip-installable, colcon-buildable in ROS Jazzy."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "puma_bag"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["data/share/README.md", "data/share/*/msg/*"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
        (f"share/{PACKAGE}/launch", glob("launch/*.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="puma560-ros team",
    maintainer_email="puma560-ros@example.org",
    description="MCAP recordings in rosbag2's layout.",
    license="Apache-2.0",
    entry_points={"console_scripts": []},
)
