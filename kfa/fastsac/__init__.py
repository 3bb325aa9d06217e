"""FastSAC (holosoma's semantics, method.md §7): networks, C51 projection, replay, observation
normalisation and the update rules. The training loop lives in the ``fast_sac`` algorithm plugin
(``kfa/plugins/algorithm/fast_sac.py``)."""
