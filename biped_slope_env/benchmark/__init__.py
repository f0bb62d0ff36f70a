"""Benchmark policies over evaluation suites and score them (the engine behind evaluate.py).

- ``suites``: the episodes (terrain, task conditions, seed) that every policy runs;
- ``episode``: one policy's episode on one spec, scored against the ground truth;
- ``stats``: success intervals, paired tests, means with intervals, results rows;
- ``report``: the rows as JSON, CSV, Markdown, a terminal table and a manifest.
"""

from .episode import run_policy_episode
from .report import RESULT_FILES, add_paired, console_table, write_results
from .stats import METRICS, aggregate, mean_ci, paired_success, wilson_interval
from .suites import PERTURBATION, SUITE_NAMES, EpisodeSpec, perturbed, suite

__all__ = ["EpisodeSpec", "suite", "perturbed", "PERTURBATION", "SUITE_NAMES",
           "run_policy_episode", "aggregate", "wilson_interval", "paired_success", "mean_ci",
           "METRICS", "RESULT_FILES", "add_paired", "console_table", "write_results"]
