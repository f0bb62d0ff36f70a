import sys

from agents.search.cmaes import main

sys.exit(main())
