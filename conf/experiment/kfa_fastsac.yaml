# @package _global_
# The full KungFuAthlete method trained as the paper trains it: experiment kfa with FastSAC
# (method.md §7). compute=gpu gives the authors' sizes; compute=cpu learns on 2 cores.
defaults:
  - kfa
  - override /algo: fast_sac

run_name: kfa_fastsac
algo:
  # kfa_paper's returns reach below the authors' v_min = -20 (a fallen episode) and above v_max = 20
  # (V <= 23 at gamma 0.99): the C51 support comes from the rewards before the first update
  # (docs/config.md, "The C51 support and the reward scale"); false: the authors' [-20, 20]
  support_from_reward: true
