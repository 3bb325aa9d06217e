# Weights & Biases through rsl-rl's logger hook. mode follows WANDB_MODE (online|offline|disabled);
# offline runs land in <run dir>/wandb and upload later with `wandb sync`.
name: wandb
project: kfa
entity: null
mode: ${oc.env:WANDB_MODE,offline}
group: ${run_name}
tags: []
