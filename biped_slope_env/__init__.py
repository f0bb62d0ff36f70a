"""biped-slope-env: the paper's biped walking controller over unknown slopes, in MuJoCo.

``import biped_slope_env`` registers ``BipedSlope-v0`` with Gymnasium; the standalone
controller is ``biped_slope_env.controller`` (it imports neither MuJoCo nor the terrain, so
the terrain names below are loaded lazily, on first use).
"""

from gymnasium.envs.registration import register, registry

from .params import DEFAULT_PARAMS, Gains, GaitParams, Params, RobotParams, SimParams

__version__ = "0.1.0"
__all__ = [
    "DEFAULT_PARAMS", "Gains", "GaitParams", "Params", "RobotParams", "SimParams",
    "SLOPE_SETS", "Terrain", "parse_terrain", "sample_terrain", "slope_set",
    "MAX_EPISODE_STEPS",
]
_TERRAIN_NAMES = ("SLOPE_SETS", "Terrain", "parse_terrain", "sample_terrain", "slope_set")

# 10 steps of T = 3 s with double support take about 34 s: 500 decisions of 0.1 s cover them
MAX_EPISODE_STEPS = 500

if "BipedSlope-v0" not in registry:
    register(id="BipedSlope-v0", entry_point="biped_slope_env.env:BipedSlopeEnv",
             max_episode_steps=MAX_EPISODE_STEPS)


def __getattr__(name: str):
    if name in _TERRAIN_NAMES:
        from . import terrain

        return getattr(terrain, name)
    raise AttributeError(f"module 'biped_slope_env' has no attribute {name!r}")
