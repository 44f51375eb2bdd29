"""Parameters of the pattern generator, grouped by topic, SI units.

The node declares each field as a ROS parameter with these defaults; config/*.yaml documents
them. ``GeneratorConfig.from_dict`` builds one from a flat mapping (unknown keys rejected).
"""

from dataclasses import dataclass, fields, replace


@dataclass(frozen=True)
class GeneratorConfig:
    #: Sample step of the generated trajectory [s] (the paper used 50 ms on H7's CPU).
    dt: float = 0.005
    #: Iteration cap of the ZMP correction (bounds the generation time, paper section 2.2).
    max_iterations: int = 6
    #: Stop iterating once the mean |desired - multibody ZMP| is below this [m] ...
    zmp_tolerance: float = 0.0002
    #: ... and its largest sample below this [m] (one correction can meet the mean and leave
    #: millimetres around a landing: 2.3 mm after a 1.4 s step from standing).
    zmp_max_tolerance: float = 0.001
    #: Samples held at zero correction at each end: 1 = paper (position only), 2 = position
    #: and velocity (smooth connection and a true stop).
    boundary_fixed_samples: int = 2
    #: Swing foot apex above the ground [m].
    swing_height: float = 0.04
    #: Share of single support at its start and end during which the swing foot only moves
    #: vertically (lift off and touch down straight) [-].
    swing_vertical_share: float = 0.15
    #: Nominal hip height above the ankle while walking [m] (0.563 m in the reset pose).
    hip_height: float = 0.54
    #: l0 = leg_length_ratio * fully stretched hip-ankle distance (Figure 4) [-].
    leg_length_ratio: float = 0.97
    #: Window of the min/mean filters that keep the hip height below sqrt(l0^2 - a^2) [s].
    hip_height_window: float = 0.3
    #: Forward offset of the desired ZMP from the sole centre during single support [m].
    zmp_offset_x: float = 0.0
    #: Duration of the stopping step, mid double support to standing still [s] (paper: 1.2).
    stopping_step_duration: float = 1.2
    #: Single support of the stopping step [s], and at least this share of the single support
    #: of the walking step before it: the stopping swing covers about half a walking swing's
    #: distance, so it is never faster than walking (after 1.6 s single supports, 0.5 s gave
    #: knee speeds up to 6 rad/s over the limit; the stop then outlasts 1.2 s).
    stopping_single_support: float = 0.5
    stopping_swing_share: float = 0.5
    #: Time for the desired ZMP to move from the support foot to between the feet at the stop [s].
    stopping_zmp_transfer: float = 0.3
    #: Least rest after that transfer [s]: the stop's momentum is taken in it, so it ends
    #: with the COM at rest above the centre of the feet (generator.py). After long steps the
    #: stop's single support leaves less, and the stop lasts longer than stopping_step_duration.
    stopping_min_rest: float = 0.3
    #: Largest shift [m] of the desired ZMP a one-step stop connected from walking may add
    #: between t2 and its landing to take the walk's momentum (generator.py); beyond it the
    #: rest is left as ZMP error. 5-30 mm from 0.1-0.25 m/s; the stance sole's half-width is
    #: 67 mm.
    stop_zmp_shift_max: float = 0.04
    #: Largest shift [m] of the desired ZMP a plan connected inside a step may add between
    #: the connection and the end of the double support after its landing (generator.py).
    inside_step_zmp_shift_max: float = 0.03
    #: Double support before the first step when starting from standing [s].
    start_double_support: float = 0.8
    #: Time over which torso height/posture and arm joints blend from the connection state into
    #: the new plan [s].
    transition_duration: float = 0.4
    #: Upper-body (arm, neck, finger) moves to a new target start this long after the
    #: connection, and take this long [s]. The torso's position and velocity at t2 belong to
    #: the executing trajectory, which did not plan for the new move: the ZMP error this
    #: leaves shrinks as exp(-delay / sqrt(z_c / g)) (0.25 s), about 0.7 mm mean at 0.15 s
    #: and 0.3 mm at 0.5 s for arms_down -> carrying while walking.
    upper_body_delay: float = 0.5
    upper_body_move_duration: float = 1.0
    #: Torso posture changes start this long after the connection [s] (they are reached at
    #: the next mid double support, as in the paper).
    posture_delay: float = 0.15

    @classmethod
    def from_dict(cls, values):
        names = {f.name for f in fields(cls)}
        unknown = set(values) - names
        if unknown:
            raise ValueError(f"unknown generator parameters: {sorted(unknown)}")
        return replace(cls(), **values)
