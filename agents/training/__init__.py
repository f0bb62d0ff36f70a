"""Training: a config (``config``), the envs a learner steps (``envs``), the learner (``model``),
its callbacks (``callbacks``), atomic saves and resumption (``saving``), model selection
(``selection``), one run from start to end (``run``, what ``train.py`` calls) and sweeps of
runs on Ray Tune (``sweep``, what ``sweep.py`` calls)."""
