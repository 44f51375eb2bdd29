from glob import glob

from setuptools import find_packages, setup

package_name = "h7_description"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        ('share/' + package_name + '/urdf', glob('urdf/*.urdf')),
        ('share/' + package_name + '/data', glob('data/*.json')),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="H7 walking maintainers",
    maintainer_email="h7-walking@example.com",
    description="The H7 humanoid description: URDF built from the EusLisp model, joint names, groups, limits, reset pose and loaders for Pinocchio and PyBullet.",
    license="BSD-3-Clause",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            'build_urdf = h7_description.urdf_builder:main',
            'describe = h7_description.describe:main',
        ],
    },
)
