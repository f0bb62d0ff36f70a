"""biped-slope-env: the paper's biped walking controller over unknown slopes, in MuJoCo.

``import biped_slope_env`` registers ``BipedSlope-v0`` with Gymnasium; the standalone
controller is ``biped_slope_env.controller`` (no Gymnasium, no MuJoCo).
"""

from gymnasium.envs.registration import register, registry

from .params import DEFAULT_PARAMS, Gains, GaitParams, Params, RobotParams, SimParams
from .terrain import SLOPE_SETS, Terrain, parse_terrain, sample_terrain, slope_set

__all__ = [
    "DEFAULT_PARAMS", "Gains", "GaitParams", "Params", "RobotParams", "SimParams",
    "SLOPE_SETS", "Terrain", "parse_terrain", "sample_terrain", "slope_set",
    "MAX_EPISODE_STEPS",
]

# 10 steps of T = 3 s with double support take about 34 s: 500 decisions of 0.1 s cover them
MAX_EPISODE_STEPS = 500

if "BipedSlope-v0" not in registry:
    register(id="BipedSlope-v0", entry_point="biped_slope_env.env:BipedSlopeEnv",
             max_episode_steps=MAX_EPISODE_STEPS)
