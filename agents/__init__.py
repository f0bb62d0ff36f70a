"""What sits on top of the environment, by job:

- ``policies``: what the benchmark walks (the hand-tuned gains, constants, schedules, SB3 runs);
- ``training``: configs, envs, learners and callbacks for ``train.py``;
- ``search``: CMA-ES searches for the contenders and the per-cell oracle;
- ``analysis``: the goals and the summaries over seeds, from a benchmark's episodes;
- ``configs``: the training configs.
"""
