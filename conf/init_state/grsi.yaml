# Start from a gravity-settled fallen state (GRSI, method.md §4; docs/grsi.md), drawn uniformly;
# root xy at the reference root xy of t0, stored root height and orientation, zero velocities.
name: grsi
path: null  # a GRSI .npz (python -m kfa.grsi generate); null: the cached set below, generated on first use
num_states: ${compute.grsi_states}  # states of the cached set: 1024 under compute=cpu and gpu (the authors' sizes: 1024 and 8192), 32 under smoke
seed: 0  # generation seed of the cached set
generate: {}  # kfa.grsi.GrsiParams overrides for the cached set, e.g. {standing_fraction: 0.5, timeout: 8.0}
