"""The four goals of a learned policy on a held-out suite, checked for one policy.

    python -m agents.analysis.goals results/heldout/episodes.json [more episodes.json ...] \\
        --policy ppo:ppo/best_model --oracle results/oracle/oracle.json [--suite dev]

The policy under test (its name in the episodes files) against every other policy in them
(the contenders) and the per-cell oracle (``agents.search.oracle``), on the same episodes:

1. **beats each contender**: the paired success difference with its bootstrap 95% interval
   (within cells); met when the interval excludes zero from above;
2. **loses in no cell by more than its interval**: for each contender, the cells where the
   paired interval of the difference, resampled within that cell, lies wholly below zero;
3. **recovers at least half the headroom** between the single constant and the oracle:
   (policy - single) / (oracle - single), and with an interval the paired difference
   policy - (single + oracle) / 2 on the same episodes (within cells), which is >= 0 exactly
   when the share is >= 50% (the share itself has no usable interval: its denominator, the
   headroom, is itself barely above zero);
4. **beats the oracle on the change courses** (cells ``change`` and ``patch``): the paired
   difference within those cells, with its interval, and beside it the smallest difference an
   interval could show there at the pair's own discordance (``stats.detectable_difference``):
   on ``dev``'s 60 such courses about 6 courses.

With ``--no-oracle`` (its ``oracle.json`` is not at hand; it takes hours to search again),
goals 1 and 2 are checked on the policy's own episodes, goals 3 and 4 are reported as
not computed, and the change and patch courses are compared with each contender instead.

Every number is descriptive of one run on one suite; the claims made from it follow
``docs/statistics.md`` (one primary comparison per contender, the rest Holm-corrected).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np

from biped_slope_env.fileio import atomic_write_text

CHANGING = ("change", "patch")  # the cells whose ground, load or friction change mid-course


def check(episodes: list[dict], policy: str, oracle: dict | None,
          learned: str = "ppo:") -> dict:
    """The four goals for ``policy``; ``oracle`` is ``agents/oracle.py``'s ``oracle.json``, or
    None for goals 1 and 2 alone (on ``policy``'s own episodes; ``headroom`` and
    ``changing_vs_oracle`` are then None). Policies whose names contain ``learned`` (other
    training seeds) are not contenders."""
    from agents.search.oracle import aligned, completions, recovered, widest
    from biped_slope_env.benchmark.stats import detectable_difference, paired_bootstrap_ci

    def changing_pair(a, b) -> dict:  # on the change and patch courses
        a, b = a[changing], b[changing]
        n = int(changing.sum())
        return dict(policy=int(a.sum()), n=n, diff=paired_bootstrap_ci(a, b, cells[changing]),
                    detectable=detectable_difference(float(np.mean(a != b)), n))

    if oracle is None:
        keys = [(e["cell"], e["seed"]) for e in episodes if e["policy"] == policy]
    else:
        recs = oracle["records"]
        keys = [(r["cell"], r["seed"]) for r in recs]
    cells = np.array([k[0] for k in keys])
    changing = np.isin(cells, CHANGING)
    a = aligned(episodes, policy, keys)
    out = dict(policy=policy, success=float(a.mean()), contenders={}, cell_losses={},
               changing_vs_contenders={})
    for name in dict.fromkeys(e["policy"] for e in episodes):
        if name == policy or learned in name:
            continue
        b = aligned(episodes, name, keys)
        d = paired_bootstrap_ci(a, b, cells)
        out["contenders"][name] = dict(success=float(b.mean()), diff=d, beaten=d[1] > 0)
        losses = []
        for c in dict.fromkeys(cells):
            m = cells == c
            dc = paired_bootstrap_ci(a[m], b[m], n_boot=2000)
            if dc[2] < 0:
                losses.append(dict(cell=str(c), diff=dc, policy=int(a[m].sum()),
                                   contender=int(b[m].sum()), n=int(m.sum())))
        out["cell_losses"][name] = losses
        if changing.any():
            out["changing_vs_contenders"][name] = dict(changing_pair(a, b),
                                                       contender=int(b[changing].sum()))
    if oracle is None:
        out["headroom"] = out["changing_vs_oracle"] = None
        return out
    orcs = completions(oracle)  # one, unless some cells' outcomes are known as counts only
    orc = orcs[0]  # means and counts are the same in every completion
    single = np.array([r["single"] for r in recs], dtype=float)
    out["headroom"] = dict(
        oracle=float(orc.mean()), single=float(single.mean()), recovered=recovered(a, single, orc),
        half_margin=widest([paired_bootstrap_ci(a, (single + o) / 2, cells) for o in orcs]),
        completions=len(orcs))
    if not changing.any():
        out["changing_vs_oracle"] = None
        return out
    pairs = [changing_pair(a, o) for o in orcs]
    out["changing_vs_oracle"] = dict(pairs[0], diff=widest([p["diff"] for p in pairs]),
                                     detectable=min(p["detectable"] for p in pairs),
                                     oracle=int(orc[changing].sum()))
    return out


def markdown(r: dict) -> str:
    def ci(d):
        return f"{d[0]:+.3f} [{d[1]:+.3f}, {d[2]:+.3f}]"

    lines = [f"Goals for {r['policy']} ({r.get('suite', '')} success {r['success']:.3f}):",
             "",
             "1. Beats each contender (paired difference, 95% interval within cells):", ""]
    for name, c in r["contenders"].items():
        lines.append(f"   - {name} ({c['success']:.3f}): {ci(c['diff'])}: "
                     f"{'met' if c['beaten'] else 'not met'}")
    lines += ["", "2. Cells lost by more than the interval (paired, within the cell):", ""]
    for name, losses in r["cell_losses"].items():
        text = ", ".join(f"{x['cell']} {x['policy']}/{x['n']} vs {x['contender']}/{x['n']}"
                         for x in losses) or "none"
        lines.append(f"   - against {name}: {text}")
    h, c = r["headroom"], r["changing_vs_oracle"]
    if h is None:
        lines += ["", "3. Headroom recovered: not computed (no oracle given)", "",
                  "4. On the change and patch courses: not computed (no oracle given)"]
    else:
        m = h["half_margin"]
        verdict = ("met" if m[1] > 0 else "met on the point estimate, not the interval"
                   if m[0] >= 0 else "not met")
        lines += ["", f"3. Headroom recovered: {100 * h['recovered']:.0f}% (oracle "
                  f"{h['oracle']:.3f}, single constant {h['single']:.3f}; the goal is 50%); "
                  f"policy - (single + oracle) / 2 = {ci(m)}: {verdict}"
                  + (f" (widest over {h['completions']} placements of the cells known as "
                     "counts only)" if h["completions"] > 1 else ""), ""]
    if h is not None and c is None:
        lines.append("4. On the change and patch courses: none in these episodes")
    elif h is not None:
        lines.append(f"4. On the change and patch courses: {c['policy']}/{c['n']} against the "
                     f"oracle's {c['oracle']}/{c['n']}, difference {ci(c['diff'])}: "
                     f"{'met' if c['diff'][1] > 0 else 'not met'} (at this discordance an "
                     f"interval excludes zero from {c['detectable']:+.3f}, "
                     f"{c['detectable'] * c['n']:.1f} courses)")
    if r["changing_vs_contenders"]:
        lines += ["", "On the change and patch courses against each contender (paired, within "
                  "the two cells):", ""]
        for name, x in r["changing_vs_contenders"].items():
            lines.append(f"   - {name}: {x['policy']}/{x['n']} vs {x['contender']}/{x['n']}, "
                         f"{ci(x['diff'])} (detectable from {x['detectable']:+.3f})")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("episodes", nargs="+", help="evaluate.py episodes.json files")
    ap.add_argument("--policy", required=True, help="the policy under test (its name there)")
    ap.add_argument("--suite", default="heldout",
                    help="the stratified suite whose episodes are judged (default: heldout)")
    ap.add_argument("--oracle", default="results/oracle/oracle.json")
    ap.add_argument("--no-oracle", action="store_true",
                    help="without an oracle: goals 1-2 only, and the change courses against "
                         "each contender")
    ap.add_argument("--learned", default="ppo:",
                    help="names containing this are other learned runs, not contenders")
    ap.add_argument("--out", default=None, help="Markdown to write (and .json beside it)")
    args = ap.parse_args(argv)
    from biped_slope_env.benchmark.merge import read_episodes

    try:
        episodes = read_episodes(args.episodes)
    except ValueError as e:
        raise SystemExit(f"error: {e}") from None
    episodes = [e for e in episodes if e.get("slope_set") == args.suite]  # a file may hold more
    names = {e["policy"] for e in episodes}
    if args.policy not in names:
        raise SystemExit(f"error: no policy {args.policy!r} on {args.suite}; there are: "
                         f"{', '.join(sorted(names)) or 'none'}")
    try:
        oracle = None if args.no_oracle else json.loads(pathlib.Path(args.oracle).read_text())
    except FileNotFoundError:
        raise SystemExit(f"error: no oracle at {args.oracle} (run python -m agents.search.oracle "
                         "first, or pass --no-oracle)") from None
    if oracle is not None and oracle.get("suite", "dev") != args.suite:
        raise SystemExit(f"error: the oracle in {args.oracle} walked {oracle.get('suite', 'dev')}, "
                         f"not {args.suite}")
    r = check(episodes, args.policy, oracle, args.learned) | {"suite": args.suite}
    text = markdown(r)
    print(text)
    if args.out:
        out = pathlib.Path(args.out)
        atomic_write_text(out, text)
        atomic_write_text(out.with_suffix(".json"), json.dumps(r, indent=2, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
