"""The manifest's weights: p(c) = w_c / Σ w (a folder without a manifest: every w_c = 1)."""

from dataclasses import dataclass

import numpy as np

from kfa.env.library_sampler import ClipSampler
from kfa.registry import register


@dataclass
class Params:
    pass


@register("clip_sampler", "weights", params=Params)
class ManifestWeights(ClipSampler):
    def probabilities(self) -> np.ndarray:
        return self.manifest_weights / self.manifest_weights.sum()
