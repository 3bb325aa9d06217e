"""Reference motions: kfa's canonical in-memory motion, forward kinematics and file formats."""

from kfa.motion.io import detect_format, load_motion, save_motion
from kfa.motion.kinematics import BodyStates, forward_kinematics, lowest_point
from kfa.motion.motion import Motion

__all__ = ["Motion", "BodyStates", "forward_kinematics", "lowest_point", "load_motion", "save_motion", "detect_format"]
