"""The benchmark's definition: the episodes every policy runs and how one is scored.

- ``suites``: the episodes (terrain, task conditions, seed) that every policy runs, and the
  fixed stratified suites (``stratified``);
- ``episode``: one policy's episode on one spec, scored against the ground truth;
- ``suite_env``: an env that walks a suite's episodes (model selection, stratified training).

The statistics, reports, plots, ledger and worker pools of a walk are the harness's
(``agents.harness``).
"""

from .episode import run_policy_episode
from .suites import PERTURBATION, SUITE_NAMES, EpisodeSpec, perturbed, suite

__all__ = ["EpisodeSpec", "suite", "perturbed", "PERTURBATION", "SUITE_NAMES",
           "run_policy_episode"]
