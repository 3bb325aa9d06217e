"""Evaluation in MuJoCo (method.md §9): ``protocol`` (``evaluate``, the table), its tracking, push and
recovery trials, contact phase, the reward report and trial rendering."""
