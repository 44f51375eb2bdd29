# Trajectory validation margins (pattern_generator.validation.ValidationMargins), paper 4.2.
# The node reads them as validation.<name>; SI units. The margins are there because sensor
# feedback modifies the legs' trajectory when it runs.
pattern_generator_node:
  ros__parameters:
    validation:
      # A leg joint must stay this far inside its range [rad] (h7_description limits).
      # Arms, fingers and neck are held to their plain range (some rest exactly on a limit).
      joint_range_margin: 0.02
      # |leg joint velocity| must stay below this share of its limit [-] (others: 1.0).
      joint_velocity_fraction: 0.9
      # Left and right leg links must stay this far apart [m]. Above 0.025 m the check uses
      # all 49 link pairs instead of the 23 (collision.REDUCED_PAIRS_MAX_MARGIN).
      collision_distance: 0.01
      # Box pairs whose conservative bound is below collision_distance + this [m] get an
      # exact fcl distance (distances near the margin are exact).
      collision_slack: 0.01
      # false skips the self-collision check (studies only).
      check_collision: true
