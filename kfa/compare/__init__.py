"""``python -m kfa.compare RUN_OR_SWEEP_DIR...``: one Table-3-shaped comparison of many run folders.

- :mod:`kfa.compare.collect` finds run folders (a folder holding ``resolved_config.yaml``) below
  the given paths, reads and checks ``metrics.json`` and ``provenance.json``, and groups the runs
  by their resolved config without the per-run keys (:data:`~kfa.compare.collect.PER_RUN_KEYS`).
- :mod:`kfa.compare.summary` computes one row per group (mean ± std over seeds, k/n summed), the
  deltas against a baseline group and the flags (budget, motion, commit).
- :mod:`kfa.compare.report` renders ``compare.md``, ``compare.csv`` and ``compare.png`` and writes
  them together, or none of them.
"""
