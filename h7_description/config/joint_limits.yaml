# H7 joint limits: the one place every package reads them from.
#
# lower/upper [rad]: the joint ranges of the EusLisp H7 model (data/h7_kinematics.json, degrees
#   there), converted to radians; the comment gives the degrees. Tests check they match the source.
# velocity [rad/s]: the source model has a placeholder of 5 rad/s for every joint. These are our
#   choices for a 2001 DC-servo humanoid with harmonic drives (about 20 W-150 W motors):
#   hip pitch, knee, ankle pitch 5.0 (the sagittal joints that do the walking, within the 4-6 rad/s
#   band reported for humanoids of that generation); hip roll and ankle roll 4.0; hip yaw and toe
#   3.0 (smaller motors); arms 3.0; neck and fingers 2.0.
# effort [N m]: source placeholder 100 N m; ours: sized so that the simulated position servos can
#   hold a 49 kg robot on one leg (hip roll/pitch and knee 150) with the smaller joints scaled down.
#   They bound the simulator's motor forces; the generator does not use them.
joints:
  neck_pitch:  # source 'head-neck-p', -60..60 deg
    lower: -1.0471975512
    upper: 1.0471975512
    velocity: 2.0
    effort: 10.0
  neck_yaw:  # source 'head-neck-y', -90..90 deg
    lower: -1.5707963268
    upper: 1.5707963268
    velocity: 2.0
    effort: 10.0
  l_hip_yaw:  # source 'lleg-crotch-y', -35..95 deg
    lower: -0.6108652382
    upper: 1.6580627894
    velocity: 3.0
    effort: 80.0
  l_hip_roll:  # source 'lleg-crotch-r', -30..35 deg
    lower: -0.5235987756
    upper: 0.6108652382
    velocity: 4.0
    effort: 150.0
  l_hip_pitch:  # source 'lleg-crotch-p', -135..40 deg
    lower: -2.3561944902
    upper: 0.6981317008
    velocity: 5.0
    effort: 150.0
  l_knee_pitch:  # source 'lleg-knee-p', 0..150 deg
    lower: 0.0000000000
    upper: 2.6179938780
    velocity: 5.0
    effort: 150.0
  l_ankle_pitch:  # source 'lleg-ankle-p', -60..80 deg
    lower: -1.0471975512
    upper: 1.3962634016
    velocity: 5.0
    effort: 120.0
  l_ankle_roll:  # source 'lleg-ankle-r', -35..21.5 deg
    lower: -0.6108652382
    upper: 0.3752457892
    velocity: 4.0
    effort: 80.0
  l_toe_pitch:  # source 'lleg-toe', -60..10 deg
    lower: -1.0471975512
    upper: 0.1745329252
    velocity: 3.0
    effort: 30.0
  r_hip_yaw:  # source 'rleg-crotch-y', -35..95 deg
    lower: -0.6108652382
    upper: 1.6580627894
    velocity: 3.0
    effort: 80.0
  r_hip_roll:  # source 'rleg-crotch-r', -30..35 deg
    lower: -0.5235987756
    upper: 0.6108652382
    velocity: 4.0
    effort: 150.0
  r_hip_pitch:  # source 'rleg-crotch-p', -135..40 deg
    lower: -2.3561944902
    upper: 0.6981317008
    velocity: 5.0
    effort: 150.0
  r_knee_pitch:  # source 'rleg-knee-p', 0..150 deg
    lower: 0.0000000000
    upper: 2.6179938780
    velocity: 5.0
    effort: 150.0
  r_ankle_pitch:  # source 'rleg-ankle-p', -60..80 deg
    lower: -1.0471975512
    upper: 1.3962634016
    velocity: 5.0
    effort: 120.0
  r_ankle_roll:  # source 'rleg-ankle-r', -35..21.5 deg
    lower: -0.6108652382
    upper: 0.3752457892
    velocity: 4.0
    effort: 80.0
  r_toe_pitch:  # source 'rleg-toe', -60..10 deg
    lower: -1.0471975512
    upper: 0.1745329252
    velocity: 3.0
    effort: 30.0
  l_shoulder_yaw:  # source 'larm-shoulder-y', -90..0 deg
    lower: -1.5707963268
    upper: 0.0000000000
    velocity: 3.0
    effort: 40.0
  l_shoulder_pitch:  # source 'larm-shoulder-p', -180..90 deg
    lower: -3.1415926536
    upper: 1.5707963268
    velocity: 3.0
    effort: 40.0
  l_shoulder_roll:  # source 'larm-shoulder-r', -20..95 deg
    lower: -0.3490658504
    upper: 1.6580627894
    velocity: 3.0
    effort: 40.0
  l_elbow_pitch:  # source 'larm-elbow-p', -140..0 deg
    lower: -2.4434609528
    upper: 0.0000000000
    velocity: 3.0
    effort: 30.0
  l_wrist_yaw:  # source 'larm-wrist-y', -150..120 deg
    lower: -2.6179938780
    upper: 2.0943951024
    velocity: 3.0
    effort: 10.0
  l_wrist_roll:  # source 'larm-wrist-r', -90..90 deg
    lower: -1.5707963268
    upper: 1.5707963268
    velocity: 3.0
    effort: 10.0
  l_wrist_pitch:  # source 'larm-wrist-p', -45..45 deg
    lower: -0.7853981634
    upper: 0.7853981634
    velocity: 3.0
    effort: 10.0
  l_finger1:  # source 'larm-finger1', -105..30 deg
    lower: -1.8325957146
    upper: 0.5235987756
    velocity: 2.0
    effort: 5.0
  l_finger2:  # source 'larm-finger2', -10..50 deg
    lower: -0.1745329252
    upper: 0.8726646260
    velocity: 2.0
    effort: 5.0
  l_finger3:  # source 'larm-finger3', -90..-2 deg
    lower: -1.5707963268
    upper: -0.0349065850
    velocity: 2.0
    effort: 5.0
  r_shoulder_yaw:  # source 'rarm-shoulder-y', -90..0 deg
    lower: -1.5707963268
    upper: 0.0000000000
    velocity: 3.0
    effort: 40.0
  r_shoulder_pitch:  # source 'rarm-shoulder-p', -180..90 deg
    lower: -3.1415926536
    upper: 1.5707963268
    velocity: 3.0
    effort: 40.0
  r_shoulder_roll:  # source 'rarm-shoulder-r', -20..95 deg
    lower: -0.3490658504
    upper: 1.6580627894
    velocity: 3.0
    effort: 40.0
  r_elbow_pitch:  # source 'rarm-elbow-p', -140..0 deg
    lower: -2.4434609528
    upper: 0.0000000000
    velocity: 3.0
    effort: 30.0
  r_wrist_yaw:  # source 'rarm-wrist-y', -150..120 deg
    lower: -2.6179938780
    upper: 2.0943951024
    velocity: 3.0
    effort: 10.0
  r_wrist_roll:  # source 'rarm-wrist-r', -90..90 deg
    lower: -1.5707963268
    upper: 1.5707963268
    velocity: 3.0
    effort: 10.0
  r_wrist_pitch:  # source 'rarm-wrist-p', -45..45 deg
    lower: -0.7853981634
    upper: 0.7853981634
    velocity: 3.0
    effort: 10.0
  r_finger1:  # source 'rarm-finger1', -105..30 deg
    lower: -1.8325957146
    upper: 0.5235987756
    velocity: 2.0
    effort: 5.0
  r_finger2:  # source 'rarm-finger2', -10..50 deg
    lower: -0.1745329252
    upper: 0.8726646260
    velocity: 2.0
    effort: 5.0
  r_finger3:  # source 'rarm-finger3', -90..-2 deg
    lower: -1.5707963268
    upper: -0.0349065850
    velocity: 2.0
    effort: 5.0
