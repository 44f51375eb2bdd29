from glob import glob

from setuptools import find_packages, setup

package_name = "h7_sim_bridge"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml") + glob("config/*.xml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="H7 walking maintainers",
    maintainer_email="h7-walking@example.com",
    description="PyBullet simulation of the H7 behind a small backend interface, and the ROS bridge node publishing clock, joint states, IMU, sole wrenches and the measured ZMP.",
    license="BSD-3-Clause",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            'h7_sim_bridge_node = h7_sim_bridge.node:main',
            'standing_demo = h7_sim_bridge.standing_demo:main',
            'render_video = h7_sim_bridge.render_video:main',
        ],
    },
)
