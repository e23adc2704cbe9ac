"""Environments (floor 2): the PettingZoo and Gymnasium faces of the simulator.

``spaces`` (observation and action spaces, unit conversions through the binding),
``config`` (match options), ``parallel`` (the PettingZoo ParallelEnv and its AEC view),
``team`` (``SoccerTeamEnv``: one team as a Gymnasium agent), ``vector`` (the match batch
and the per-agent Gymnasium VectorEnv), ``render`` (the pygame window).
Imports ``teams`` and ``_core`` only.
"""
