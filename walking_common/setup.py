from setuptools import find_packages, setup

package_name = "walking_common"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="H7 walking maintainers",
    maintainer_email="h7-walking@example.com",
    description="Node plumbing shared by the walking packages: one main() for every node "
                "(init with the package YAML, spin, a clean exit on Ctrl-C / SIGTERM).",
    license="BSD-3-Clause",
    tests_require=["pytest"],
)
