from glob import glob

from setuptools import find_packages, setup

package_name = "pattern_generator"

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
    description="Walking pattern generator that follows the desired ZMP on the full H7 multibody model, 3-step trajectories connected online, validated before they run.",
    license="BSD-3-Clause",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            'pattern_generator_node = pattern_generator.node:main',
        ],
    },
)
