from glob import glob

from setuptools import find_packages, setup

package_name = "footprint_planner"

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
    description="Footprint planner (Nishiwaki et al. 2002, section 4.2): landing positions from the desired torso motion, limited for reachability; keyboard and joystick teleop.",
    license="BSD-3-Clause",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            'footprint_planner_node = footprint_planner.node:main',
            'teleop_keyboard = footprint_planner.teleop_keyboard_node:main',
            'joy_teleop = footprint_planner.joy_teleop_node:main',
        ],
    },
)
