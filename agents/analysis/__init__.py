"""From a benchmark's episodes to its verdicts: the goals (``goals``) and the summaries over
training seeds (``seeds_summary``)."""
