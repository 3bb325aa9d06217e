"""kfa: KungFuAthlete-style motion tracking and fall recovery for the Unitree G1 on MuJoCo."""

__version__ = "0.1.0"
