"""Every clip of the library equally likely: p(c) = 1/K."""

from dataclasses import dataclass

import numpy as np

from kfa.env.library_sampler import ClipSampler
from kfa.registry import register


@dataclass
class Params:
    pass


@register("clip_sampler", "uniform", params=Params)
class UniformClips(ClipSampler):
    def probabilities(self) -> np.ndarray:
        return np.full(self.num_clips, 1.0 / self.num_clips)
