from glob import glob

from setuptools import find_packages, setup

package_name = "trajectory_manager"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="H7 walking maintainers",
    maintainer_email="h7-walking@example.com",
    description="Trajectory manager: keeps the generated trajectories, splices them in at the connection time, drives the servo references at 1 kHz; MCAP recorder and bag tool.",
    license="BSD-3-Clause",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            'trajectory_manager_node = trajectory_manager.node:main',
            'recorder = trajectory_manager.recorder_node:main',
            'bag = trajectory_manager.bag:main',
        ],
    },
)
