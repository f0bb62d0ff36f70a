"""The environment's reference page, rendered from the ``BipedSlopeEnv`` docstring.

    python -m biped_slope_env.reference > docs/environment.md

The docstring is the one copy of the env's reference tables (Gymnasium's convention); this
renders it as Markdown for ``docs/``, with the optional observation tails laid out from their
declarations in ``observation.py``. A test checks that ``docs/environment.md`` is this output.
"""

from __future__ import annotations

import inspect
import re

__all__ = ["environment_markdown"]


def _tail_table(structure: dict, fields: tuple, notes: dict) -> list[str]:
    rows = ["| indices | field | what |", "|---|---|---|"]
    for name, _ in fields:
        i, n = structure[name]
        where = f"{i}" if n == 1 else f"{i}-{i + n - 1}"
        rows.append(f"| {where} | `{name}` | {notes.get(name, '')} |")
    return rows


def _field_notes(module_source: str, tuple_name: str) -> dict:
    """The comment beside each field of a declaration in ``observation.py``."""
    block = module_source.split(f"{tuple_name} = (", 1)[1].split("\n)", 1)[0]
    return {m.group(1): m.group(2).strip() for m in
            re.finditer(r'\("(\w+)", [^)]*\),\s*#\s*(.*)', block)}


def environment_markdown() -> str:
    from . import observation
    from .env import BipedSlopeEnv

    doc = inspect.getdoc(BipedSlopeEnv)
    doc = re.sub(r"``([^`]+)``", r"`\1`", doc)  # reST literals to Markdown
    doc = re.sub(r"^## ", "## ", doc, flags=re.M)
    src = inspect.getsource(observation)
    lines = ["# The environment: `BipedSlope-v0`", "",
             "<!-- Rendered from the BipedSlopeEnv docstring by `python -m "
             "biped_slope_env.reference > docs/environment.md`; edit the docstring, not this "
             "page. -->", "",
             "```python",
             "import gymnasium as gym",
             "import biped_slope_env  # registers BipedSlope-v0", "",
             'env = gym.make("BipedSlope-v0", step_period_s=(1.0, 3.0), payload_kg=(0, 5))',
             'obs, info = env.reset(seed=0)  # or options={"terrain": [(0.22, 7.18)]}',
             "obs, reward, terminated, truncated, info = env.step(env.action_space.sample())",
             "```", "", doc, "",
             "## The observation's optional tails", "",
             f"`controller_obs=True` appends ({observation.CONTROLLER_OBS_SIZE} numbers in all):",
             "", *_tail_table(observation.CONTROLLER_OBSERVATION_STRUCTURE,
                              observation.CONTROLLER_OBSERVATION_FIELDS,
                              _field_notes(src, "CONTROLLER_OBSERVATION_FIELDS")), "",
             f"`step_obs=True` (with `controller_obs`) appends ({observation.STEP_OBS_SIZE} in "
             "all):", "",
             *_tail_table(observation.STEP_OBSERVATION_STRUCTURE,
                          observation.STEP_OBSERVATION_FIELDS,
                          _field_notes(src, "STEP_OBSERVATION_FIELDS")), "",
             "`biped_slope_env.observation.observation_field(obs, name)` reads any field by "
             "name."]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(environment_markdown(), end="")
