"""Screen learned policies on fresh changing courses before spending seeds on them (the online-tuning study)

    python benchmarks/changing_screen.py --generation 916 \\
        --pair runs/residual_change_arc/s0=models/ppo_seeds/s0 \\
        --pair runs/residual_change_arc/s1=models/ppo_seeds/s1 \\
        --policy constant:models/constant_strat.json --workers 2 --out results/screen_arc

Goal 4 is decided on ``heldout``'s 60 changing courses, which resolve a paired difference only
from about 6 courses; a lever is therefore screened on a fresh ``train``-role draw (never
``val`` or ``heldout``) of ``--change`` change and ``--patch`` friction-patch courses. Each
``--pair NEW=OLD`` is a variant and the policy it is compared with (the same parent, say); every
policy walks the same courses, and the pairs' differences are pooled over pairs, paired within
pair and cell (``stats.paired_bootstrap_ci``). ``--reuse`` takes an earlier screen's outcomes
of the same policy files on the same courses (matched by cell and seed), so a screen grows by
pairs without walking the old ones again. Writes ``episodes.json`` and ``screen.md``. A
diagnostic may be screened here that ``evaluate.py`` refuses: ``teacher:RUN``, a policy whose
actor reads the true conditions (``agents/teacher.py``).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np
from tqdm import tqdm

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))  # agents/ at the root

from agents.policies import PolicyError, load_policy, run_job  # noqa: E402
from biped_slope_env.benchmark.stats import paired_bootstrap_ci  # noqa: E402
from biped_slope_env.benchmark.stratified import stratified_suite  # noqa: E402
from biped_slope_env.fileio import atomic_write_text  # noqa: E402
from biped_slope_env.workers import process_pool  # noqa: E402


def screen(ok: dict[str, np.ndarray], cells: list[str], pairs: list[tuple[str, str]]) -> str:
    """The table: each policy's successes, each pair's paired difference and the pooled one."""
    n = len(cells)
    counts = ", ".join(f"{c} {cells.count(c)}" for c in dict.fromkeys(cells))
    lines = [f"{n} fresh changing courses ({counts})", "", "| policy | successes |", "|---|---:|"]
    lines += [f"| {p} | {int(v.sum())}/{n} |" for p, v in ok.items()]
    lines += ["", "| new minus old | won / lost | difference [95% CI] |", "|---|---:|---:|"]
    for new, old in pairs:
        a, b = ok[new], ok[old]
        d = paired_bootstrap_ci(a, b, cells)
        lines.append(f"| {new} − {old} | {int((a > b).sum())} / {int((a < b).sum())} | "
                     f"{d[0]:+.3f} [{d[1]:+.3f}, {d[2]:+.3f}] |")
    if len(pairs) > 1:
        a = np.concatenate([ok[new] for new, _ in pairs])
        b = np.concatenate([ok[old] for _, old in pairs])
        strata = [f"{i}:{c}" for i in range(len(pairs)) for c in cells]
        d = paired_bootstrap_ci(a, b, strata)
        lines.append(f"| pooled over the {len(pairs)} pairs | {int((a > b).sum())} / "
                     f"{int((a < b).sum())} | {d[0]:+.3f} [{d[1]:+.3f}, {d[2]:+.3f}] |")
    return "\n".join(lines) + "\n"


def reused(files: list[list[dict]], specs: list[str], keys: list[tuple]) -> dict:
    """Outcomes (1/0, in the order of ``keys``, (cell, seed) pairs) of the policies in ``specs``
    that an earlier screen walked on exactly these courses; the others are walked again."""
    ok = {}
    for old in files:
        for s in specs:
            mine = {(e["cell"], e["seed"]): float(e["success"]) for e in old if e["policy"] == s}
            if set(mine) == set(keys):
                ok[s] = np.array([mine[k] for k in keys])
    return ok


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pair", action="append", default=[], metavar="NEW=OLD",
                    help="a variant and the policy it is compared with (evaluate.py specs)")
    ap.add_argument("--policy", action="append", default=[], help="walked beside, not paired")
    ap.add_argument("--generation", type=int, required=True,
                    help="the train-role draw: a fresh one, not a search's or a screen's before")
    ap.add_argument("--change", type=int, default=48)
    ap.add_argument("--patch", type=int, default=48)
    ap.add_argument("--reuse", action="append", default=[], metavar="EPISODES_JSON",
                    help="an earlier screen's episodes.json: policies it walked on these same "
                         "courses are not walked again")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="results/screen")
    args = ap.parse_args(argv)
    try:
        pairs = [tuple(p.split("=")) for p in args.pair]
        if not pairs or any(len(p) != 2 for p in pairs):
            raise PolicyError("give at least one --pair NEW=OLD")
        specs = list(dict.fromkeys([s for p in pairs for s in p] + args.policy))
        for s in specs:  # a bad spec is one line here, not a traceback from a worker
            load_policy(s)
    except (PolicyError, ValueError) as e:
        raise SystemExit(f"error: {e}") from None
    courses = stratified_suite("train", per_cell=0, change=args.change, patch=args.patch,
                               generation=args.generation)
    keys = [(c.cell, c.seed) for c in courses]
    try:
        ok = reused([json.loads(pathlib.Path(f).read_text()) for f in args.reuse], specs, keys)
    except (OSError, ValueError) as e:
        raise SystemExit(f"error: --reuse: {e}") from None
    todo = [s for s in specs if s not in ok]
    jobs = [(s, c, False, False) for s in todo for c in courses]
    with process_pool(args.workers) as pool:
        res = list(tqdm(pool.map(run_job, jobs), total=len(jobs), desc="episodes"))
    n = len(courses)
    ok.update({s: np.array([float(r["success"]) for r in res[i * n:(i + 1) * n]])
               for i, s in enumerate(todo)})
    ok = {s: ok[s] for s in specs}
    cells = [c.cell for c in courses]
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "episodes.json", json.dumps(
        [dict(policy=s, cell=c.cell, seed=c.seed, success=bool(v))
         for s in specs for c, v in zip(courses, ok[s], strict=True)]))
    text = screen(ok, cells, pairs)
    atomic_write_text(out / "screen.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
