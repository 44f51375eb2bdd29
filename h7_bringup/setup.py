from glob import glob

from setuptools import find_packages, setup

package_name = "h7_bringup"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.xml")),
        ("share/" + package_name + "/launch", glob("launch/*.launch.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="H7 walking maintainers",
    maintainer_email="h7-walking@example.com",
    description="Bring-up of the H7 walking system: the launcher of its nodes as processes, "
                "the walking demo (scenarios, monitor, reports), the multi-host setup and the "
                "bag video.",
    license="BSD-3-Clause",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            "walking_demo = h7_bringup.walking_demo:main",
            "scripted_teleop = h7_bringup.scripted_teleop_node:main",
            "bag_video = h7_bringup.bag_video:main",
        ],
    },
)
