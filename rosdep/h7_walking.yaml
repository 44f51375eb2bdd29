# rosdep rules for the Python packages this workspace imports that have no key in
# ros/rosdistro (python3-pybullet-pip has one there). Use it on a full ROS 2 install:
#   echo "yaml file://$PWD/rosdep/h7_walking.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/50-h7-walking.list
#   rosdep update && rosdep install --from-paths . --ignore-src -y
# test/test_package_dependencies.py checks that every such key the package.xml files use is
# here.
python3-fcl-pip:
  debian:
    pip:
      packages: [python-fcl]
  ubuntu:
    pip:
      packages: [python-fcl]
python3-mcap-pip:
  debian:
    pip:
      packages: [mcap]
  ubuntu:
    pip:
      packages: [mcap]
python3-mcap-ros2-pip:
  debian:
    pip:
      packages: [mcap-ros2-support]
  ubuntu:
    pip:
      packages: [mcap-ros2-support]
python3-meshcat-pip:
  debian:
    pip:
      packages: [meshcat]
  ubuntu:
    pip:
      packages: [meshcat]
python3-foxglove-sdk-pip:
  debian:
    pip:
      packages: [foxglove-sdk]
  ubuntu:
    pip:
      packages: [foxglove-sdk]
