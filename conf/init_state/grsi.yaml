# Start from a gravity-settled fallen state (GRSI, method.md §4; docs/grsi.md), drawn uniformly;
# root xy at the reference root xy of t0, stored root height and orientation, zero velocities.
name: grsi
path: null  # a GRSI .npz (python -m kfa.grsi generate); null: the cached set below, generated on first use
num_states: 1024  # states of the cached set (the authors' sizes: 1024 and 8192)
seed: 0  # generation seed of the cached set
generate: {}  # kfa.grsi.GrsiParams overrides for the cached set, e.g. {standing_fraction: 0.5, timeout: 8.0}
