"""Batched MuJoCo tracking environment."""
