"""The Online Balancer (Nishiwaki et al. 2002, Figure 6): a ROS-free 1 kHz stabilizer."""

from .balancer import BalancerOutput, Measurement, OnlineBalancer, Reference
from .errors import BalancerError, InvalidGains, InvalidMeasurement
from .gains import BalancerGains
from .kinematics import LegKinematics
from .zmp_distribution import clip_to_sole, distribute

__all__ = ["BalancerError", "BalancerGains", "BalancerOutput", "InvalidGains",
           "InvalidMeasurement", "LegKinematics", "Measurement", "OnlineBalancer", "Reference",
           "clip_to_sole", "distribute"]
