import sys

from agents.harness.workers import exit_on_interrupt
from agents.search.cmaes import KEPT, main

sys.exit(exit_on_interrupt(main, "agents.search", KEPT))
