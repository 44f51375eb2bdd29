"""Trajectory manager: keeps the generated trajectories, splices them in at the connection time,
drives the servo references at 1 kHz; MCAP recorder and bag tool.

The core (everything imported here) is ROS-free; ``trajectory_manager.node`` is the rclpy node.
"""

from .acceptance import Decision, Jump, Reason, judge, measure_jump
from .errors import InvalidParameter, InvalidQuery, MalformedTrajectory, TrajectoryManagerError
from .info import TrajectoryInfo, parse_info
from .manager import Chunk, Event, TrajectoryManager
from .pairing import AnswerPairing, LateHalf, PairedAnswer, answer_key
from .params import AcceptanceParams, ManagerParams, ScheduleParams, StreamParams, WatchdogParams
from .sampling import Samples, ceil_to_tick, hermite, interp_zmp, sample_trajectory, tick_times
from .schedule import GenerationRequest, Phase, RequestScheduler, RequestState, walking_phase
from .store import StoredTrajectory, make_trajectory, reorder_columns, resample_zmp
from .streaming import ChunkStreamer, ChunkWindow, TickStats
from .watchdog import FeedbackWatchdog, WatchdogState

__all__ = [
    "AcceptanceParams", "AnswerPairing", "Chunk", "ChunkStreamer", "ChunkWindow", "Decision",
    "Event", "FeedbackWatchdog", "GenerationRequest", "InvalidParameter", "InvalidQuery", "Jump",
    "LateHalf", "MalformedTrajectory", "ManagerParams", "PairedAnswer", "Phase", "Reason",
    "RequestScheduler", "RequestState", "Samples", "ScheduleParams", "StoredTrajectory",
    "StreamParams", "TickStats", "TrajectoryInfo", "TrajectoryManager", "TrajectoryManagerError",
    "WatchdogParams", "WatchdogState", "answer_key", "ceil_to_tick", "hermite", "interp_zmp",
    "judge", "make_trajectory", "measure_jump", "parse_info", "reorder_columns", "resample_zmp",
    "sample_trajectory", "tick_times", "walking_phase",
]
