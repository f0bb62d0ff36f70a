"""The environment's reference page, rendered from the ``BipedSlopeEnv`` docstring.

    python -m biped_slope_env.environment_page > docs/environment.md

The docstring is the one copy of the env's reference tables (Gymnasium's convention); this
renders it as Markdown for ``docs/``, with the optional observation tails laid out from their
declarations in ``observation.py``. A test checks that ``docs/environment.md`` is this output.
"""

from __future__ import annotations

import inspect
import re

__all__ = ["environment_markdown"]


def environment_markdown() -> str:
    from . import observation
    from .env import BipedSlopeEnv

    doc = inspect.getdoc(BipedSlopeEnv)
    doc = re.sub(r"``([^`]+)``", r"`\1`", doc)  # reST literals to Markdown
    doc = re.sub(r"^## ", "## ", doc, flags=re.M)
    lines = ["# The environment: `BipedSlope-v0`", "",
             "<!-- Rendered from the BipedSlopeEnv docstring by `python -m "
             "biped_slope_env.environment_page > docs/environment.md`; edit the docstring, not "
             "this page. -->", "",
             "```python",
             "import gymnasium as gym",
             "import biped_slope_env  # registers BipedSlope-v0", "",
             'env = gym.make("BipedSlope-v0", step_period_s=(1.0, 3.0), payload_kg=(0, 5))',
             'obs, info = env.reset(seed=0)  # or options={"terrain": [(0.22, 7.18)]}',
             "obs, reward, terminated, truncated, info = env.step(env.action_space.sample())",
             "```", "", doc, "",
             "## The observation's optional tails", "",
             f"`controller_obs=True` appends ({observation.CONTROLLER_OBS_SIZE} numbers in all):",
             "", observation.field_table("CONTROLLER_OBSERVATION_FIELDS"), "",
             f"`step_obs=True` (with `controller_obs`) appends ({observation.STEP_OBS_SIZE} in "
             "all):", "",
             observation.field_table("STEP_OBSERVATION_FIELDS"), "",
             "`biped_slope_env.observation.observation_field(obs, name)` reads any field by "
             "name."]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(environment_markdown(), end="")
