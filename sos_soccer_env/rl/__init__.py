"""Reinforcement learning (floor 3): the Stable-Baselines3 VecEnv with parameter sharing
(``sb3``) and the PPO baselines (``baselines``, console script ``sos-baselines``).
Imports ``envs``, ``teams`` and ``_core`` only.
"""
