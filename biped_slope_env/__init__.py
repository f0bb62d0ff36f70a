"""biped-slope-env: the paper's biped walking controller over unknown slopes, in MuJoCo.

``import biped_slope_env`` registers ``BipedSlope-v0`` with Gymnasium (when Gymnasium is
installed); the standalone controller is ``biped_slope_env.controller``. It imports neither
MuJoCo, the terrain nor Gymnasium, so the terrain names below are loaded lazily, on first use,
and the registration is skipped where Gymnasium is missing.
"""

from .params import DEFAULT_PARAMS, Gains, GaitParams, Params, RobotParams, SimParams

__version__ = "0.1.0"
__all__ = [
    "DEFAULT_PARAMS", "Gains", "GaitParams", "Params", "RobotParams", "SimParams",
    "SLOPE_SETS", "Terrain", "parse_terrain", "sample_terrain", "slope_set",
]
_TERRAIN_NAMES = ("SLOPE_SETS", "Terrain", "parse_terrain", "sample_terrain", "slope_set")

try:  # the controller, the plant and the simulation need no Gymnasium: only the env does
    from gymnasium.envs.registration import register, registry
except ModuleNotFoundError:
    pass
else:
    # no max_episode_steps: the env truncates at its own time limit, derived from the course
    # length and the episode's step period (BipedSlopeEnv, "Episode end")
    if "BipedSlope-v0" not in registry:
        register(id="BipedSlope-v0", entry_point="biped_slope_env.env:BipedSlopeEnv")


def __getattr__(name: str):
    if name in _TERRAIN_NAMES:
        from . import terrain

        return getattr(terrain, name)
    raise AttributeError(f"module 'biped_slope_env' has no attribute {name!r}")
