"""The goals a learned policy must meet on a stratified suite, its contenders corrected together.

    python -m agents.analysis.goals results/final/episodes.json [more episodes.json ...] \\
        --policy models/ppo --seeds ppo_seeds/ --seeds models/ppo \\
        --oracle results/oracle/oracle.json [--suite final]

The policy under test (its name in the episodes files) against every other policy in them (the
contenders: the hand-tuned gains ``baseline`` among them; names containing ``--learned`` are
other learned runs, not contenders), on the same episodes. The unit is the episode, or, on a
suite of nuisance variants, the group of an episode's variants scored as the fraction walked
(``stats.unit_scores``); intervals are paired bootstraps resampling units within cells.

- **(a) beats each contender**: the paired success difference, its bootstrap p Holm-adjusted
  over the contenders, and its interval at its Holm step's level (``stats.holm_intervals``);
  met when every contender's adjusted interval excludes zero from above.
- **(b) not worse anywhere**: in every family x T band (``change`` and ``patch`` bands of their
  own), against every contender, a one-sided paired test at 5% of "the policy walks less",
  uncorrected (the stricter choice for a claim of no loss), with its power to find a true drop
  of ``--drop`` (0.2) at that band's size and spread (``stats.one_sided_power``; the spread is
  at least what such a drop implies); and on the slow, loaded downhills (``SLOW_LOADED_DOWN``)
  the policy walks at least as often as the hand-tuned gains.
- **(c) beats the oracle on the changing courses**: on the ``change`` and ``patch`` cells,
  the paired difference with the per-cell oracle (``agents.search.oracle``: the best constant
  for the cell, found on train-role draws) with a 95% interval excluding zero.
- **(d) the recipe, not the seed**: each training seed's success (the policies whose names
  contain a ``--seeds`` text) minus the best contender's on the same suite, and the t-interval
  of their mean over the seeds; met with at least ``MIN_SEEDS`` seeds and the interval above 0.

Every number is descriptive of one run on one suite; they are claims only on a held-out suite
walked once (``docs/statistics.md``).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np

from biped_slope_env.fileio import atomic_write_text

CHANGING = ("change", "patch")  # the cells whose ground, load or friction change mid-course
SLOW_LOADED_DOWN = "down|T2.3-3.0|2.5-5kg"
BASELINE = "baseline"  # the hand-tuned gains' name in the episodes files
MIN_SEEDS = 5
ALPHA = 0.05
LEARNED = ("ppo:", "sac:", "tqc:")  # how evaluate.py names an SB3 run's models


def scores(episodes: list[dict], name: str) -> tuple[np.ndarray, np.ndarray, list]:
    """``name``'s unit scores, the units' cells and keys (``stats.unit_scores``)."""
    from agents.harness.stats import unit_scores

    mine = [e for e in episodes if e["policy"] == name and e.get("cell")]
    if not mine:
        raise ValueError(f"{name}: no episodes on a stratified suite")
    v, cells, keys = unit_scores(mine)
    return v, np.array(cells), keys


def aligned(episodes: list[dict], name: str, keys: list) -> np.ndarray:
    """``name``'s unit scores in the order of ``keys``; a ``ValueError`` unless it walked
    exactly those units."""
    v, _, mine = scores(episodes, name)
    index = dict(zip(mine, v, strict=True))
    if set(index) != set(keys):
        raise ValueError(f"{name}: its episodes are not the policy under test's")
    return np.array([index[k] for k in keys])


def band_of(cell: str) -> str:
    """The family x T band of a cell (``change`` and ``patch`` are bands of their own)."""
    return cell if cell in CHANGING else "|".join(cell.split("|")[:2])


def oracle_records(oracle: dict) -> list[dict]:
    """The oracle's records (``oracle.json``) as episode records of a policy named ``oracle``;
    records known as counts only (``oracle`` None) are left out."""
    return [dict(policy="oracle", cell=r["cell"], seed=r["seed"], success=bool(r["oracle"]),
                 **({"group": r["group"]} if r.get("group") else {}))
            for r in oracle["records"] if r["oracle"] is not None]


def check(episodes: list[dict], policy: str, oracle: dict | None = None,
          learned: tuple[str, ...] = LEARNED, seeds: tuple[str, ...] = (),
          drop: float = 0.2) -> dict:
    """The goals (a)-(d) for ``policy`` on ``episodes`` (one suite's)."""
    from agents.harness.stats import (
        detectable_difference,
        holm_intervals,
        one_sided_power,
        paired_bootstrap_test,
    )

    a, cells, keys = scores(episodes, policy)
    names = list(dict.fromkeys(e["policy"] for e in episodes))
    contenders = [n for n in names if n != policy and not any(m in n for m in learned)
                  and not any(s in n for s in seeds)]
    if not contenders:
        raise ValueError("no contender in the episodes")
    them = {n: aligned(episodes, n, keys) for n in contenders}
    out = dict(policy=policy, units=len(keys), success=float(a.mean()), drop=drop,
               contenders={n: float(v.mean()) for n, v in them.items()})
    # (a)
    tests = {n: paired_bootstrap_test(a, v, cells) for n, v in them.items()}
    out["a"] = holm_intervals(tests, ALPHA)
    out["a_met"] = all(t["significant"] and t["diff"] > 0 for t in out["a"].values())
    # (b)
    bands = np.array([band_of(c) for c in cells])
    rows = []
    for band in dict.fromkeys(bands.tolist()):
        m = bands == band
        n = int(m.sum())
        worst = None
        for name, v in them.items():
            t = paired_bootstrap_test(a[m], v[m], cells[m], n_boot=4000)
            d = a[m] - v[m]
            sd = max(float(d.std(ddof=1)) if n > 1 else 0.0, float(np.sqrt(drop - drop**2)))
            row = dict(band=band, contender=name, n=n, policy=float(a[m].mean()),
                       other=float(v[m].mean()), diff=t["diff"], p_less=t["p_less"],
                       loss=bool(t["p_less"] < ALPHA), power=one_sided_power(n, sd, drop))
            rank = (row["loss"], -row["p_less"], -row["diff"])  # the closest contender
            if worst is None or rank > (worst["loss"], -worst["p_less"], -worst["diff"]):
                worst = row
            if row["loss"]:
                rows.append(row)
        out.setdefault("b_bands", []).append(worst)
    out["b_losses"] = rows
    slow = cells == SLOW_LOADED_DOWN
    if BASELINE in them and slow.any():
        out["b_slow_loaded_down"] = dict(n=int(slow.sum()), policy=float(a[slow].mean()),
                                         baseline=float(them[BASELINE][slow].mean()))
    else:
        out["b_slow_loaded_down"] = None
    sl = out["b_slow_loaded_down"]
    out["b_met"] = not rows and (sl is None or sl["policy"] >= sl["baseline"])
    # (c)
    out["c"] = None
    changing = np.isin(cells, CHANGING)
    if oracle is not None and changing.any():
        o = _aligned_subset(oracle_records(oracle), keys, changing)
        t = paired_bootstrap_test(a[changing], o[changing], cells[changing])
        lo, hi = np.quantile(t["boots"], [ALPHA / 2, 1 - ALPHA / 2])
        out["c"] = dict(n=int(changing.sum()), policy=float(a[changing].mean()),
                        oracle=float(o[changing].mean()), diff=t["diff"], low=float(lo),
                        high=float(hi), met=bool(lo > 0),
                        detectable=detectable_difference(
                            float(np.mean(a[changing] != o[changing])), int(changing.sum())))
    # (d)
    out["d"] = None
    runs = [n for n in names if any(s in n for s in seeds)]
    if runs:
        from scipy import stats

        best = max(them, key=lambda n: them[n].mean())
        diffs = [float(aligned(episodes, n, keys).mean() - them[best].mean()) for n in runs]
        k = len(diffs)
        mean = float(np.mean(diffs))
        half = float(stats.t.ppf(0.975, k - 1) * np.std(diffs, ddof=1) / np.sqrt(k)) \
            if k > 1 else float("nan")
        out["d"] = dict(best_contender=best, seeds=dict(zip(runs, diffs, strict=True)),
                        mean=mean, low=mean - half, high=mean + half,
                        met=bool(k >= MIN_SEEDS and mean - half > 0))
    return out


def _aligned_subset(recs: list[dict], keys: list, changing: np.ndarray) -> np.ndarray:
    """The oracle's scores on the changing units (nan elsewhere: (c) reads only those, and some
    of its other cells may be known as counts only)."""
    v, _, mine = scores(recs, "oracle")
    index = dict(zip(mine, v, strict=True))
    want = [k for k, c in zip(keys, changing, strict=True) if c]
    if not set(want) <= set(index):
        raise ValueError("the oracle's records do not cover the changing courses walked")
    return np.array([index[k] if c else np.nan for k, c in zip(keys, changing, strict=True)])


def markdown(r: dict) -> str:
    def ci(d, lo, hi):
        return f"{d:+.3f} [{lo:+.3f}, {hi:+.3f}]"

    verdict = {True: "met", False: "not met", None: "not computed"}
    lines = [f"Goals for {r['policy']} on {r.get('suite', 'the suite')} ({r['units']} units, "
             f"success {r['success']:.3f}):", "",
             f"(a) beats each contender (Holm over {len(r['a'])}): "
             f"{verdict[r['a_met']]}", "",
             "| contender | success | difference [Holm-level interval] | level | p (Holm) |",
             "|---|---:|---:|---:|---:|"]
    for name, t in r["a"].items():
        lines.append(f"| {name} | {r['contenders'][name]:.3f} | "
                     f"{ci(t['diff'], t['low'], t['high'])} | {100 * t['level']:.1f}% | "
                     f"{t['p_holm']:.4f} |")
    sl = r["b_slow_loaded_down"]
    lines += ["", f"(b) not worse in any family x T band (one-sided 5%, power against a drop "
              f"of {r['drop']:.1f}): {verdict[r['b_met']]}", "",
              "| band | units | policy | closest contender | its success | difference | "
              "p (policy less) | power |", "|---|---:|---:|---|---:|---:|---:|---:|"]
    for b in r["b_bands"]:
        lines.append(f"| {b['band']} | {b['n']} | {b['policy']:.3f} | {b['contender']} | "
                     f"{b['other']:.3f} | {b['diff']:+.3f} | {b['p_less']:.3f} | "
                     f"{b['power']:.2f} |")
    if r["b_losses"]:
        lines += ["", "Losses: " + ", ".join(f"{x['band']} against {x['contender']} "
                                             f"({x['diff']:+.3f}, p {x['p_less']:.3f})"
                                             for x in r["b_losses"])]
    if sl is not None:
        lines += ["", f"Slow, loaded downhills ({SLOW_LOADED_DOWN}, {sl['n']} units): the "
                  f"policy {sl['policy']:.3f}, the hand-tuned gains {sl['baseline']:.3f}"]
    c = r["c"]
    lines += [""]
    if c is None:
        lines.append("(c) against the oracle on the changing courses: not computed")
    else:
        lines.append(f"(c) against the oracle on the changing courses ({c['n']} units): "
                     f"{c['policy']:.3f} against {c['oracle']:.3f}, "
                     f"{ci(c['diff'], c['low'], c['high'])}: {verdict[c['met']]} (at this "
                     f"discordance an interval excludes zero from {c['detectable']:+.3f})")
    d = r["d"]
    lines += [""]
    if d is None:
        lines.append("(d) across seeds: not computed")
    else:
        lines.append(f"(d) across {len(d['seeds'])} seeds, minus the best contender "
                     f"({d['best_contender']}): mean {ci(d['mean'], d['low'], d['high'])} "
                     f"(t-interval): {verdict[d['met']]}; per seed "
                     + ", ".join(f"{v:+.3f}" for v in d["seeds"].values()))
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("episodes", nargs="+", help="evaluate.py episodes.json files")
    ap.add_argument("--policy", required=True, help="the policy under test (its name there)")
    ap.add_argument("--suite", default="final",
                    help="the stratified suite whose episodes are judged, by the name its "
                         "episodes were walked under (default: final; the walks of 2026-12-23 "
                         "and 24 are heldout's, today's dev2)")
    ap.add_argument("--oracle", default=None, help="the per-cell oracle's oracle.json, for (c)")
    ap.add_argument("--seeds", action="append", default=[], metavar="TEXT",
                    help="the training seeds for (d): policies whose names contain this "
                         "(repeatable)")
    ap.add_argument("--learned", action="append", default=None, metavar="TEXT",
                    help="names containing this are other learned runs, not contenders "
                         f"(repeatable; default: {', '.join(LEARNED)}, as SB3 runs are named)")
    ap.add_argument("--drop", type=float, default=0.2,
                    help="the drop in success whose power (b) states (default: 0.2)")
    ap.add_argument("--out", default=None, help="Markdown to write (and .json beside it)")
    args = ap.parse_args(argv)
    from agents.harness.merge import read_episodes

    try:
        episodes = read_episodes(args.episodes)
    except ValueError as e:
        raise SystemExit(f"error: {e}") from None
    episodes = [e for e in episodes if e.get("slope_set") == args.suite]  # a file may hold more
    names = {e["policy"] for e in episodes}
    if args.policy not in names:
        raise SystemExit(f"error: no policy {args.policy!r} on {args.suite}; there are: "
                         f"{', '.join(sorted(names)) or 'none'}")
    oracle = None
    if args.oracle:
        try:
            oracle = json.loads(pathlib.Path(args.oracle).read_text())
        except (OSError, ValueError) as e:
            raise SystemExit(f"error: --oracle {args.oracle}: {e}") from None
        if oracle.get("suite", "dev") != args.suite:
            raise SystemExit(f"error: the oracle in {args.oracle} walked "
                             f"{oracle.get('suite', 'dev')}, not {args.suite}")
    try:
        r = check(episodes, args.policy, oracle, tuple(args.learned or LEARNED),
                  tuple(args.seeds), args.drop)
    except ValueError as e:
        raise SystemExit(f"error: {e}") from None
    r["suite"] = args.suite
    text = markdown(r)
    print(text)
    if args.out:
        out = pathlib.Path(args.out)
        atomic_write_text(out, text)
        atomic_write_text(out.with_suffix(".json"), json.dumps(r, indent=2, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
