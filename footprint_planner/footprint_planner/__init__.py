"""Footprint planner (Nishiwaki et al. 2002, section 4.2): landing positions from the desired torso motion, limited for reachability; keyboard and joystick teleop."""
