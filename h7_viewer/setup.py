from glob import glob

from setuptools import find_packages, setup

package_name = "h7_viewer"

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
    description="Live views of the walking H7: a Foxglove WebSocket server (tf, robot description, markers and the walking topics) and a meshcat browser view.",
    license="BSD-3-Clause",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            'foxglove_server = h7_viewer.foxglove_node:main',
            'meshcat_view = h7_viewer.meshcat_node:main',
        ],
    },
)
