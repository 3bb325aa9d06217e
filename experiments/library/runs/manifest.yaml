clips:
- name: default
  path: /work/study2/kfa/assets/motions/default_horse_punch_single_leg.npz
  weight: 1.0
  tags:
  - Ground
  - real
- name: holosoma_crawl_slope
  path: /work/shared/motions/holosoma_crawl_slope.npz
  weight: 1.0
  tags:
  - Ground
  - real
- name: kfa969_single_leg_stance_qpos
  path: /work/shared/motions/kfa969_single_leg_stance_qpos.npz
  weight: 1.0
  tags:
  - Ground
  - real
- name: synthetic_squat
  path: synthetic_squat.npz
  weight: 1.0
  tags:
  - Ground
  - synthetic
- name: synthetic_jump
  path: synthetic_jump.npz
  weight: 1.0
  tags:
  - Jump
  - synthetic
- name: synthetic_sway
  path: synthetic_sway.npz
  weight: 1.0
  tags:
  - Ground
  - synthetic
