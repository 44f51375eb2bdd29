"""PyBullet simulation of the H7 behind a small backend interface, and the ROS bridge node publishing clock, joint states, IMU, sole wrenches and the measured ZMP."""
