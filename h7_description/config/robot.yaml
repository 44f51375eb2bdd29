# H7 model facts that are not in the EusLisp source, and the choices made to build the URDF.
# Every length in metres, every angle in radians, masses in kilograms; frames REP-103
# (x forward, y left, z up), expressed in the frame of the link named.

# Known reset pose from the shared H7 notes: hip pitch -17.54 deg, knee 42.976 deg,
# ankle pitch -25.435 deg (the three sum to zero: soles flat), hips 0.643 m above the soles.
# Joints not listed are at zero (arms hanging, neck straight, fingers open), except the third
# finger joints, whose range (-90..-2 deg) does not include zero: they rest at its open end.
reset_pose:
  l_finger3: -0.0349065850
  r_finger3: -0.0349065850
  l_hip_pitch: -0.3061307
  l_knee_pitch: 0.7500761
  l_ankle_pitch: -0.4439268
  r_hip_pitch: -0.3061307
  r_knee_pitch: 0.7500761
  r_ankle_pitch: -0.4439268

# Sole rectangle: the foot and toe links together span the source's foot bounding box,
# 0.0805 m behind the ankle to 0.165 m ahead of it, 0.135 m wide, 0.080 m below the ankle.
# The l_sole/r_sole frames sit at the centre of that rectangle on the sole plane, axes
# parallel to the foot link's.
sole:
  heel_behind_ankle: 0.0805
  toe_ahead_of_ankle: 0.165
  width: 0.135
  ankle_height: 0.080
  # Thickness of the flat foot plates used as collision/contact boxes.
  plate_thickness: 0.030

# Frames without mass.
frames:
  imu_link: {parent: base_link, xyz: [0.0, 0.0, 0.0]}
  # "wrist to hand frame 0.18 m" in the shared notes: the grasp point below the wrist pitch axis.
  l_hand: {parent: l_hand_link, xyz: [0.0, 0.0, -0.18]}
  r_hand: {parent: r_hand_link, xyz: [0.0, 0.0, -0.18]}

# Leg collision capsules (a cylinder plus a sphere at each end in the URDF, which every URDF
# tool accepts; the self-collision check in pattern_generator reads them back as capsules).
# Segment ends in the link frame (origin at the link's joint), radius from the source's
# bounding boxes (about half the narrower horizontal extent).
capsules:
  thigh_link: {top: [-0.010, 0.0, -0.045], bottom: [-0.020, 0.0, -0.275], radius: 0.055}
  shank_link: {top: [-0.005, 0.0, -0.010], bottom: [-0.005, 0.0, -0.265], radius: 0.050}

# Passive joint dynamics given to the simulator (N m s/rad); small, as in a geared servo's
# back-driven friction, so that the position servo is what holds the robot.
joint_damping: 0.05
