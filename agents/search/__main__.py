import sys

from agents.search.cmaes import KEPT, main
from biped_slope_env.workers import exit_on_interrupt

sys.exit(exit_on_interrupt(main, "agents.search", KEPT))
