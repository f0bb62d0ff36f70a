"""A fixed policy on the selection episodes a config's runs are evaluated on (val, 43 spread
over it, less agents/configs/val_saturated.json): where a residual's learner starts.

    python experiments/contenders-and-heldout/screens/base_on_selection.py \
        schedule:models/contenders/context.json out.json
"""

import json
import sys

from agents.policies import load_policy
from agents.training.selection import load_skip, selection_suite
from biped_slope_env.benchmark import run_policy_episode

skip = load_skip("agents/configs/val_saturated.json", ["val"], 43)
specs = selection_suite(["val"], 43, skip)
out = {}
for spec in specs:
    policy = load_policy(sys.argv[1])
    r = run_policy_episode(policy, spec, env_kwargs=getattr(policy, "env_kwargs", None))
    out[spec.seed] = bool(r["success"])
print(len(specs), sum(out.values()), sum(out.values()) / len(specs))
with open(sys.argv[2], "w") as f:
    json.dump(out, f)
