# TensorBoard event files beside train/metrics.jsonl: tensorboard --logdir <run folder>/train
name: tensorboard
