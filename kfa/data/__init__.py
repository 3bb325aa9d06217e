"""Motion data pipeline (python -m kfa.data): info, convert, root height drift correction
(Algorithm 1), Savitzky–Golay smoothing, batch processing, Ground/Jump classification and
dataset statistics. See docs/data.md."""

from kfa.data.classify import Classification, ContactParams, airborne_mask, classify_heights
from kfa.data.height import HeightParams, HeightResult, fix_height
from kfa.data.smoothing import SmoothParams, adaptive_window, smooth
from kfa.data.stats import ClipStats, clip_stats, group_table
from kfa.motion.ground import GroundHeights, ground_heights

__all__ = ["Classification", "ContactParams", "airborne_mask", "classify_heights", "GroundHeights",
           "ground_heights", "HeightParams", "HeightResult", "fix_height", "SmoothParams", "adaptive_window",
           "smooth", "ClipStats", "clip_stats", "group_table"]
