# @package _global_
# The full KungFuAthlete method trained as the paper trains it: experiment kfa with FastSAC
# (method.md §7). compute=gpu gives the authors' sizes; compute=cpu learns on 2 cores.
defaults:
  - kfa
  - override /algo: fast_sac

run_name: kfa_fastsac
