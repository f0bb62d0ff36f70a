"""Black-box searches for the contenders (``cmaes``: the best constant and gain schedules) and
the per-cell oracle (``oracle``). ``python -m agents.search`` runs ``cmaes``."""
