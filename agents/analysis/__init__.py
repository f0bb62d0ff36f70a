"""From runs and a benchmark's episodes to what they show: the goals (``goals``), the summaries
over training seeds (``seeds_summary``), learning curves (``learning_curve``), success against
decisions (``sample_efficiency``) and a learned policy distilled into a schedule
(``distill``)."""
