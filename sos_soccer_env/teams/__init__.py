"""Teams (floor 1): controllers that map a team's (players, 13) inputs to (players, 4) outputs.

``bots``: the scripted teams (still, random, chase). ``policies``: the ``Policy``
protocol, evolved genomes (``EvolvedTeam``), PPO models (``PPOTeam``), ``PolicyBatch``
and ``load_policy``. Imports only the binding ``_core`` (and numpy).
"""
