"""Training: a config (``config``), the envs a learner steps (``envs``), the learner (``model``),
its callbacks (``callbacks``), atomic saves and resumption (``saving``), and learning curves
(``learning_curve``). ``train.py`` is the command that sequences them."""
