# kfa's primary config. Every group mirrors a plugin kind (kfa/plugins/<kind>/) or a core part.
# Run:  python -m kfa.run +experiment=ablation_beyondmimic [group=option] [key=value ...]
defaults:
  - kfa_schema
  - robot: g1_29dof
  - motion: default
  - env: tracking
  - reward: kfa_paper
  - termination: kfa_paper
  - observation: beyondmimic
  - sampler: uniform
  - clip_sampler: uniform
  - init_state: reference
  - recovery: none
  - domain_rand: none
  - assist: none
  - algo: rsl_ppo
  - eval: default
  - logger: none
  - compute: cpu
  - _self_

seed: 0
run_name: kfa  # experiments set their own; names the output folder and the wandb group
resume: null  # a checkpoint file or a run folder to continue training from

hydra:
  callbacks:
    # on bad input, remove only what this run created (never a folder that existed before)
    kfa_run_dir_guard:
      _target_: kfa.launch.run_dirs.RunDirGuard
  run:
    # variants get their own folders: outputs/ablation_beyondmimic/<date>_algo=reference_replay
    dir: outputs/${run_name}/${now:%Y-%m-%d_%H-%M-%S}${kfa_suffix:${hydra.job.override_dirname}}
  sweep:
    # one sweep root holds every job, whichever experiment each runs
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}_${run_name}${kfa_suffix:${hydra.job.override_dirname}}
  job:
    config:
      override_dirname:
        kv_sep: "="
        item_sep: "__"
        exclude_keys: [experiment, hydra.launcher.n_jobs, compute]
