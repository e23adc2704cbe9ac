"""Cluster (floor 4): evolution on a Ray cluster (``ray_executor``, used by
``sos-evolve train --executor ray``).
"""
