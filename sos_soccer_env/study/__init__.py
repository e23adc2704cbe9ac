"""Studies (floor 3): the league of every kind of team (``league``, console script
``sos-league``). Imports ``envs``, ``teams`` and ``_core`` only.
"""
