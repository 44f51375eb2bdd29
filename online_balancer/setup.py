from glob import glob

from setuptools import find_packages, setup

package_name = "online_balancer"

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
    description="The Online Balancer (Nishiwaki et al. 2002, Figure 6): a ROS-free 1 kHz "
                "stabilizer of the leg joint references.",
    license="BSD-3-Clause",
    tests_require=["pytest"],
)
