"""What training algorithms share: checkpoints, the wall-clock budget, log writers, training curves,
the reward-scale report, ONNX export and its URDF."""
