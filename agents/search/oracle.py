"""The per-condition oracle: the best constant gains for each cell, found by searching on it.

    python -m agents.search.oracle --pool models/contenders/constant.json \\
        --pool models/contenders/constant_strat.json \\
        --single models/contenders/constant_strat.json \\
        --progress models/contenders/constant_strat.progress.json \\
        --knots models/contenders/searched_T.json --round3 16 --out results/oracle

A single constant must serve every cell; an oracle that knows the cell may pick a different
constant for each. The gap is the *headroom* that conditioning on what the controller knows (a
schedule, a learned policy) could at most recover with constants; on the ``change`` and
``patch`` courses the oracle is the best constant for the whole changing course, which only
online tuning can beat. Per cell, on that cell's own fresh ``train``-role draws (never a val,
dev or dev2 episode), with common random numbers:

1. candidates: the hand-tuned gains, the ``--pool`` files, each generation's best of a search
   (``--progress``), and each knot of a searched schedule (``--knots``);
2. round 1: every candidate walks ``--round1`` episodes; round 2: the best ``--keep`` and
   ``--perturb`` Gaussian perturbations of the winner walk ``--round2`` more;
3. round 3 (``--round3 N``): the round-2 leaders (within ``--margin`` successes) and
   ``--single`` walk N more; the pick has the most successes over rounds 2 and 3, ties to the
   single constant, then to the mean return (``final_pick``);
4. each pick, and ``--single``, walks its cell's episodes of ``--suite`` (``dev`` unless
   told).

Written to ``--out``: ``search.json`` (every round's scores; an interrupted run resumes after
its last finished round), ``oracle.json`` (the picks, their outcomes per cell on the suite)
and ``headroom.md``.
``--picks FILE`` walks the picks an earlier search recorded without searching again (each name
rebuilt from the same pool, ``perturbations``), and checks the recorded counts cell by cell;
``--compare EPISODES_JSON`` compares the oracle in ``--out`` with every policy of an
``evaluate.py`` run on the same episodes (``compare.md``).

The picks are a lower bound on the true per-cell optimum (a finite search), so the headroom is
a lower bound too.
"""

from __future__ import annotations

import argparse
import itertools
import json
import pathlib
import sys
import time

import numpy as np

from agents.harness.workers import exit_on_interrupt, process_pool
from biped_slope_env.fileio import atomic_write_text

SEARCH_SEED = 9_000  # the train-role generation base of the oracle's per-cell draws
SINGLE = "single"  # the single constant's name in round 3 when no earlier round kept it


def _run(args):
    from agents.policies import ConstantPolicy
    from biped_slope_env.benchmark import run_policy_episode

    action, spec = args
    r = run_policy_episode(ConstantPolicy(action), spec)
    return bool(r["success"]), float(r["return"])


def pool_members(files: list[str], progress: list[str],
                 knots: list[str] = ()) -> dict[str, list[float]]:
    """Named candidate constants, duplicates (same action) dropped. A pool file is named by its
    stem, so two files with one stem are a ``ValueError`` (the second would replace the first
    silently)."""
    members = {"hand-tuned": [0.0] * 6}
    for f in files:
        name = pathlib.Path(f).stem
        if name in members:
            raise ValueError(f"--pool {f}: a second pool file named {name!r}; rename one")
        members[name] = json.loads(pathlib.Path(f).read_text())["action"]
    for f in progress:
        for h in json.loads(pathlib.Path(f).read_text()):
            x = np.clip(h["best_x"], -1, 1).tolist()
            members[f"{pathlib.Path(f).name.split('.')[0]}:gen{h['generation']}"] = x
    for f in knots:
        table = json.loads(pathlib.Path(f).read_text())
        if len(table["inputs"]) != 1:
            raise ValueError(f"{f}: --knots takes a one-input schedule")
        for g, a in zip(table["grid"][0], table["actions"], strict=True):
            members[f"{pathlib.Path(f).stem}@{table['inputs'][0]}={g:g}"] = list(a)
    out, seen = {}, set()
    for name, a in members.items():
        key = tuple(round(float(v), 9) for v in a)
        if key not in seen:
            seen.add(key)
            out[name] = [float(v) for v in a]
    return out


def cell_draws(cell: str, n: int, round_: int) -> list:
    """``n`` fresh train-role episodes of one cell, for one search round."""
    from biped_slope_env.benchmark.stratified import ROLE_SEEDS, cells, draw_cell

    rng = np.random.default_rng([ROLE_SEEDS["train"], SEARCH_SEED + cells().index(cell),
                                 round_])
    return [draw_cell(cell, rng) for _ in range(n)]


def perturbations(winner: list[float], cell_index: int, n: int, sigma: float) -> list[list]:
    """Round 2's ``n`` Gaussian perturbations of a cell's round-1 winner (σ ``sigma``, clipped to
    [-1, 1]), drawn from a generator seeded by the cell alone: ``name+perturbK`` is the K-th."""
    rng = np.random.default_rng([SEARCH_SEED, cell_index])
    w = np.asarray(winner, dtype=float)
    return [np.clip(w + sigma * rng.standard_normal(6), -1, 1).tolist() for _ in range(n)]


def resolve_pick(name: str, cell_index: int, members: dict[str, list[float]],
                 single: list[float], sigma: float) -> list[float]:
    """The gains a recorded pick's name stands for: a pool member, ``single``, or
    ``member+perturbK`` (rebuilt by ``perturbations``); a ``ValueError`` for any other name."""
    base, _, k = name.partition("+perturb")
    if name == SINGLE:
        return list(single)
    if base not in members or (k and not k.isdigit()):
        raise ValueError(f"pick {name!r}: not in the pool ({', '.join(members)})")
    return perturbations(members[base], cell_index, int(k) + 1, sigma)[-1] if k \
        else list(members[base])


def _best(scores: dict[str, np.ndarray]) -> list[str]:
    """Names by (successes, mean return), best first; ``scores[name]`` rows are (ok, return)."""
    return sorted(scores, key=lambda n: (scores[n][:, 0].sum(), scores[n][:, 1].mean()),
                  reverse=True)


def search(members: dict[str, list[float]], cell_names: list[str], args, pool, saved: dict,
           save, single: list[float]) -> dict:
    """Every round for every cell (one map per round, so both workers stay busy)."""
    from tqdm import tqdm

    saved.setdefault("round1", {})
    todo = [c for c in cell_names if c not in saved["round1"]]
    if todo:
        jobs, keys = [], []
        for c in todo:
            for s in cell_draws(c, args.round1, 1):
                for n, a in members.items():
                    jobs.append((a, s))
                    keys.append((c, n))
        res = list(tqdm(pool.map(_run, jobs), total=len(jobs), desc="oracle round 1"))
        r1 = {c: {n: [] for n in members} for c in todo}
        for (c, n), r in zip(keys, res, strict=True):
            r1[c][n].append(r)
        saved["round1"].update(r1)
        save()
    r1 = {c: {n: np.array(v, dtype=float) for n, v in d.items()}
          for c, d in saved["round1"].items()}
    saved.setdefault("round2", {})
    saved.setdefault("round2_candidates", {})
    todo = [c for c in cell_names if c not in saved["round2"]]
    if todo:
        cand = {}
        for c in todo:
            ranked = _best(r1[c])
            cand[c] = {n: members[n] for n in ranked[:args.keep]}
            for k, x in enumerate(perturbations(members[ranked[0]], cell_names.index(c),
                                                args.perturb, args.sigma)):
                cand[c][f"{ranked[0]}+perturb{k}"] = x
        jobs, keys = [], []
        for c in todo:
            for s in cell_draws(c, args.round2, 2):
                for n, a in cand[c].items():
                    jobs.append((a, s))
                    keys.append((c, n))
        res = list(tqdm(pool.map(_run, jobs), total=len(jobs), desc="oracle round 2"))
        r2 = {c: {n: [] for n in cand[c]} for c in todo}
        for (c, n), r in zip(keys, res, strict=True):
            r2[c][n].append(r)
        saved["round2"].update(r2)
        saved["round2_candidates"].update(cand)
        save()
    if args.round3 > 0:
        return confirm(cell_names, args, pool, saved, save, single)
    picks = {}
    for c in cell_names:
        r2 = {n: np.array(v, dtype=float) for n, v in saved["round2"][c].items()}
        name = _best(r2)[0]
        picks[c] = dict(name=name, action=saved["round2_candidates"][c][name],
                        successes=int(r2[name][:, 0].sum()), n=len(r2[name]))
    return picks


def _single_name(cand: dict[str, list[float]], single: list[float]) -> str:
    """The single constant's name among ``cand``, or ``SINGLE`` when it is not one of them."""
    for n, a in cand.items():
        if np.allclose(a, single, atol=1e-9):
            return n
    return SINGLE


def final_pick(scores: dict[str, np.ndarray], single_name: str) -> str:
    """Round 3's pick: the most successes; a tie goes to the single constant, else to the
    higher mean return. ``scores[name]`` rows are (ok, return)."""
    best = max(v[:, 0].sum() for v in scores.values())
    return single_name if scores[single_name][:, 0].sum() == best else _best(scores)[0]


def finalists(c: str, saved: dict, margin: int, single: list[float]) -> dict[str, list[float]]:
    """Round 3's candidates for cell ``c``: the round-2 leaders (within ``margin`` successes of
    the best) and the single constant, under its round-2 name if it was one, else ``SINGLE``."""
    r2 = {n: np.array(v, dtype=float) for n, v in saved["round2"][c].items()}
    top = max(v[:, 0].sum() for v in r2.values())
    cand2 = saved["round2_candidates"][c]
    out = {n: cand2[n] for n in _best(r2) if r2[n][:, 0].sum() >= top - margin}
    out.setdefault(_single_name(cand2, single), list(single))
    return out


def confirm(cell_names: list[str], args, pool, saved: dict, save, single: list[float]) -> dict:
    """Round 3: every cell's ``finalists`` walk ``--round3`` further draws; the single constant
    also walks the round-2 draws if it was not a round-2 candidate, so every finalist is scored
    on the same round-2 + round-3 episodes. The pick has the most successes on them; a tie goes
    to the single constant (the oracle leaves it only where the cell's draws say another
    constant is better), then to the mean return. Finalists already walked are not rerun."""
    from tqdm import tqdm

    r3 = saved.setdefault("round3", {})
    fin = {c: finalists(c, saved, args.margin, single) for c in cell_names}
    jobs, keys = [], []
    for c in cell_names:
        for n, a in fin[c].items():
            if n in r3.get(c, {}):
                continue
            draws = [] if n in saved["round2"][c] else cell_draws(c, args.round2, 2)
            for s in draws + cell_draws(c, args.round3, 3):  # stored in this order
                jobs.append((a, s))
                keys.append((c, n))
    if jobs:
        res = list(tqdm(pool.map(_run, jobs), total=len(jobs), desc="oracle round 3"))
        for (c, n), r in zip(keys, res, strict=True):
            r3.setdefault(c, {}).setdefault(n, []).append(r)
        save()
    picks = {}
    for c in cell_names:
        scores = {n: np.array(saved["round2"][c].get(n, []) + r3[c][n], dtype=float)
                  for n in fin[c]}
        name = final_pick(scores, _single_name(fin[c], single))
        picks[c] = dict(name=name, action=fin[c][name],
                        successes=int(scores[name][:, 0].sum()), n=len(scores[name]))
    return picks


def recorded_picks(path: str, members: dict[str, list[float]], single: list[float],
                   sigma: float) -> tuple[dict, int]:
    """Picks recorded by an earlier search (``{"search_episodes": N, "cells": {cell: {"name",
    "successes", "n"}}}``), their gains rebuilt from the pool by ``resolve_pick``, so that an
    oracle whose ``oracle.json`` was lost walks again without its search; and ``N``."""
    from biped_slope_env.benchmark.stratified import cells

    rec = json.loads(pathlib.Path(path).read_text())
    names = cells()
    if set(rec["cells"]) != set(names):
        raise ValueError(f"the cells are not the stratified ones ({len(rec['cells'])} given, "
                         f"{len(names)} expected)")
    picks = {c: dict(name=p["name"], action=resolve_pick(p["name"], names.index(c), members,
                                                         single, sigma),
                     successes=int(p["successes"]), n=int(p["n"]))
             for c, p in rec["cells"].items()}
    return picks, int(rec["search_episodes"])


def recorded_outcomes(result: dict, rec: dict, path: str) -> None:
    """Where a picks file (``recorded_picks``) names pool members that may not be the original
    search's (``unsure``: rebuilt from a search run again, whose generations may differ), the
    walked outcomes of those cells are not the recorded oracle's: the recorded count is kept
    (``cells[c]["oracle"]``, the walked one as ``walked``), and the records become that count,
    all 1 or all 0, or, in between, unknown (None; ``ambiguous_cells`` gives the count, and
    ``completions`` every placement of it). Every other cell's walked counts are checked
    against the recorded ones (``unreproduced_cells``)."""
    unsure = set(rec.get("unsure", []))
    result["picks_file"], result["unreproduced_cells"], result["ambiguous_cells"] = path, [], {}
    for c, t in result["cells"].items():
        r = rec["cells"][c]
        if t["pick"].partition("+perturb")[0] in unsure and "on_suite" in r:
            t["walked"], t["oracle"] = t["oracle"], int(r["on_suite"])
            known = None if 0 < t["oracle"] < t["n"] else bool(t["oracle"])
            for x in result["records"]:
                if x["cell"] == c:
                    x["oracle"] = known
            if known is None:
                result["ambiguous_cells"][c] = t["oracle"]
        elif "on_suite" in r and (r["on_suite"], r.get("single_on_suite", t["single"])) != \
                (t["oracle"], t["single"]):
            result["unreproduced_cells"].append(c)
    ok = sum(t["oracle"] for t in result["cells"].values())
    result["oracle_success"] = ok / len(result["records"])
    print(f"{len(result['cells']) - len(result['unreproduced_cells'])} of "
          f"{len(result['cells'])} cells as recorded; not reproduced: "
          f"{', '.join(result['unreproduced_cells']) or 'none'}; known as counts only: "
          f"{', '.join(f'{c} ({k})' for c, k in result['ambiguous_cells'].items()) or 'none'}")


def extends(old: dict, config: dict) -> bool:
    """Whether a search saved with settings ``old`` can go on under ``config``: every setting it
    was made with is the same, and ``config`` may only add some (a third round)."""
    return all(k in config and config[k] == v for k, v in old.items())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pool", action="append", default=[], help="a constant-gains JSON")
    ap.add_argument("--progress", action="append", default=[],
                    help="a search's progress file: each generation's best joins the pool")
    ap.add_argument("--knots", action="append", default=[],
                    help="a one-input schedule JSON: each knot's gains join the pool")
    ap.add_argument("--compare", metavar="EPISODES_JSON", default=None,
                    help="compare the oracle in --out with an evaluate.py run; no search")
    ap.add_argument("--picks", metavar="PICKS_JSON", default=None,
                    help="no search: walk the picks recorded in this file on --suite (names "
                         "resolved against the pool, as the search named them)")
    ap.add_argument("--single", default=None,
                    help="the single constant (JSON) to compare with, chosen on val beforehand")
    ap.add_argument("--round1", type=int, default=3, help="episodes per candidate, round 1")
    ap.add_argument("--round2", type=int, default=8, help="episodes per candidate, round 2")
    ap.add_argument("--round3", type=int, default=0,
                    help="episodes per finalist, round 3 (0: pick on round 2 alone)")
    ap.add_argument("--margin", type=int, default=0,
                    help="round-2 candidates within this many successes of the best go on")
    ap.add_argument("--keep", type=int, default=3, help="round-1 survivors per cell")
    ap.add_argument("--perturb", type=int, default=3,
                    help="perturbations of the round-1 winner per cell")
    ap.add_argument("--sigma", type=float, default=0.3,
                    help="perturbation std [action units]")
    ap.add_argument("--suite", default="dev", choices=("dev", "dev2"),
                    help="the stratified suite the picks walk (default: dev)")
    ap.add_argument("--out", default="results/oracle")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    if args.compare:
        return compare_main(args.compare, pathlib.Path(args.out))
    if args.single is None:
        ap.error("--single is required for a search")
    from tqdm import tqdm

    from agents.policies import ConstantPolicy
    from biped_slope_env.benchmark.stratified import cells, stratified_suite

    try:
        members = pool_members(args.pool, args.progress, args.knots)
    except (OSError, ValueError, KeyError) as e:
        raise SystemExit(f"error: {e}") from None
    single = ConstantPolicy.load(args.single).action.tolist()
    cell_names = cells()
    walked = stratified_suite(args.suite)
    outdir = pathlib.Path(args.out)
    outdir.mkdir(parents=True, exist_ok=True)
    state_file = outdir / "search.json"
    config = dict(members=members, round1=args.round1, round2=args.round2, keep=args.keep,
                  perturb=args.perturb, sigma=args.sigma)
    if args.round3 > 0:
        config.update(round3=args.round3, margin=args.margin, single=single)
    if args.picks:
        try:
            picks, n_search = recorded_picks(args.picks, members, single, args.sigma)
        except (OSError, ValueError, KeyError) as e:
            raise SystemExit(f"error: --picks {args.picks}: {e}") from None
    else:
        saved = json.loads(state_file.read_text()) if state_file.exists() else {}
        if saved and not extends(saved.get("config", {}), config):
            raise SystemExit(f"error: {state_file} was written with other settings; "
                             "remove it or pass the same ones")
        saved["config"] = config

        def save():
            atomic_write_text(state_file, json.dumps(saved))

    t0 = time.time()
    with process_pool(args.workers) as pool:
        if not args.picks:  # a search (``--picks`` has its picks already)
            picks = search(members, cell_names, args, pool, saved, save, single)
            n_search = sum(len(v) for r in ("round1", "round2", "round3")
                           for d in saved.get(r, {}).values() for v in d.values())
        jobs = [(picks[s.cell]["action"], s) for s in walked] + [(single, s) for s in walked]
        out = np.array(list(tqdm(pool.map(_run, jobs), total=len(jobs),
                                 desc=f"picks on {args.suite}")), dtype=float)
    n = len(walked)
    oracle_ok, single_ok = out[:n, 0], out[n:, 0]
    table = {}
    for c in cell_names:
        m = np.array([s.cell == c for s in walked])
        table[c] = dict(pick=picks[c]["name"], action=picks[c]["action"],
                        searched=f"{picks[c]['successes']}/{picks[c]['n']}",
                        n=int(m.sum()), oracle=int(oracle_ok[m].sum()),
                        single=int(single_ok[m].sum()))
    result = dict(suite=args.suite, pool=members, single=args.single, search_episodes=n_search,
                  oracle_success=float(oracle_ok.mean()),
                  single_success=float(single_ok.mean()), cells=table,
                  records=[dict(cell=s.cell, seed=s.seed, oracle=bool(a), single=bool(b))
                                   for s, a, b in zip(walked, oracle_ok, single_ok,
                                                      strict=True)],
                  wall_s=time.time() - t0,
                  command=" ".join(["python -m agents.search.oracle", *sys.argv[1:]]))
    if args.picks:
        recorded_outcomes(result, json.loads(pathlib.Path(args.picks).read_text()), args.picks)
    atomic_write_text(outdir / "oracle.json", json.dumps(result, indent=2))
    atomic_write_text(outdir / "headroom.md", headroom_markdown(result))
    print(f"oracle {result['oracle_success']:.3f} vs single constant ({args.single}) "
          f"{single_ok.mean():.3f} on {args.suite}; wrote {outdir}/oracle.json, headroom.md")
    return 0


def aligned(episodes: list[dict], name: str, keys: list[tuple]) -> np.ndarray:
    """``name``'s successes (1/0) on the oracle's episodes, in the order of ``keys``
    ((cell, seed) pairs); a ``ValueError`` unless it walked exactly those episodes."""
    mine = {(e["cell"], e["seed"]): float(e["success"]) for e in episodes
            if e["policy"] == name and e.get("cell")}
    if set(mine) != set(keys):
        raise ValueError(f"{name}: its episodes are not the oracle's episodes")
    return np.array([mine[k] for k in keys])


def recovered(v: np.ndarray, single: np.ndarray, oracle: np.ndarray) -> float:
    """The share of the oracle's headroom over the single constant that ``v`` recovers."""
    head = oracle.mean() - single.mean()
    return float((v.mean() - single.mean()) / head) if head > 0 else float("nan")


def completions(oracle: dict) -> list[np.ndarray]:
    """The oracle's per-episode outcomes (1/0, in the order of its records): one array,
    or, where ``ambiguous_cells`` gives a cell whose count alone is known (its records' ``oracle``
    is None: a rebuilt pick that may not be the original, ``--picks``), one array for every
    placement of that count among the cell's episodes."""
    recs = oracle["records"]
    base = np.array([np.nan if r["oracle"] is None else float(r["oracle"]) for r in recs])
    cells = np.array([r["cell"] for r in recs])
    slots = [(np.flatnonzero(np.isnan(base) & (cells == c)), int(k))
             for c, k in oracle.get("ambiguous_cells", {}).items()]
    if sum(len(i) for i, _ in slots) != int(np.isnan(base).sum()):
        raise ValueError("an oracle record without an outcome lies outside ambiguous_cells")
    out = []
    for choice in itertools.product(*(itertools.combinations(i, k) for i, k in slots)):
        o = np.nan_to_num(base, nan=0.0)
        for ones in choice:
            o[list(ones)] = 1.0
        out.append(o)
    return out


def widest(intervals: list[tuple]) -> tuple[float, float, float]:
    """(mean, the lowest low, the highest high) of intervals of one mean (over ``completions``:
    every placement has the same counts, so the same mean)."""
    return (float(intervals[0][0]), float(min(i[1] for i in intervals)),
            float(max(i[2] for i in intervals)))


def compare(oracle: dict, episodes: list[dict]) -> dict:
    """The oracle against each evaluated policy on the same episodes (intervals widened
    over ``completions`` where the oracle's outcomes are known per cell only)."""
    from agents.harness.stats import paired_bootstrap_ci, stratified_bootstrap_ci

    recs = oracle["records"]
    key = [(r["cell"], r["seed"]) for r in recs]
    cells = [r["cell"] for r in recs]
    orcs = completions(oracle)
    orc = orcs[0]  # for means and counts, the same in every completion
    single = np.array([r["single"] for r in recs], dtype=float)
    head = orc.mean() - single.mean()
    out = dict(suite=oracle.get("suite", "dev"),
               oracle=widest([stratified_bootstrap_ci(o, cells) for o in orcs]),
               single=float(single.mean()), headroom=float(head), policies={},
               completions=len(orcs))
    for name in dict.fromkeys(e["policy"] for e in episodes):
        v = aligned(episodes, name, key)
        row = dict(success=float(v.mean()),
                   diff=widest([paired_bootstrap_ci(v, o, cells) for o in orcs]),
                   headroom_recovered=recovered(v, single, orc))
        for c in ("change", "patch"):
            m = np.array([k[0] == c for k in key])
            if m.any():
                row[c] = [int(v[m].sum()), int(orc[m].sum()), int(m.sum())]
        out["policies"][name] = row
    return out


def compare_markdown(cmp: dict) -> str:
    m, lo, hi = cmp["oracle"]
    lines = [f"Per-cell oracle on {cmp.get('suite', 'dev')}: {m:.3f} [{lo:.3f}, {hi:.3f}] "
             "(stratified bootstrap); "
             f"the single constant {cmp['single']:.3f}; headroom {cmp['headroom']:+.3f}.", "",
             "| policy | success | minus the oracle [95% CI] | headroom recovered | "
             "change courses (policy / oracle) | patch courses (policy / oracle) |",
             "|---|---:|---:|---:|---:|---:|"]
    for name, r in cmp["policies"].items():
        d, a, b = r["diff"]
        ch = "{}/{} of {}".format(*r["change"]) if "change" in r else ""
        pa = "{}/{} of {}".format(*r["patch"]) if "patch" in r else ""
        lines.append(f"| {name} | {r['success']:.3f} | {d:+.3f} [{a:+.3f}, {b:+.3f}] | "
                     f"{100 * r['headroom_recovered']:.0f}% | {ch} | {pa} |")
    return "\n".join(lines) + "\n"


def compare_main(episodes_file: str, outdir: pathlib.Path) -> int:
    oracle = json.loads((outdir / "oracle.json").read_text())
    cmp = compare(oracle, json.loads(pathlib.Path(episodes_file).read_text()))
    text = compare_markdown(cmp)
    atomic_write_text(outdir / "compare.md", text)
    atomic_write_text(outdir / "compare.json", json.dumps(cmp, indent=2))
    print(text)
    return 0


def headroom_markdown(result: dict) -> str:
    """Per cell: the oracle's pick, its successes on the suite and the single constant's."""
    from agents.harness.report import md_cell
    from agents.harness.stats import paired_bootstrap_ci

    recs = result["records"]
    single, cells = [r["single"] for r in recs], [r["cell"] for r in recs]
    d, lo, hi = widest([paired_bootstrap_ci(o, single, cells) for o in completions(result)])
    lines = [f"Per-condition oracle (the best of {len(result['pool'])} constants and local "
             f"perturbations, searched per cell on {result['search_episodes']} train-role "
             f"episodes) against the single constant ({result['single']}, chosen on val), on "
             f"{result.get('suite', 'dev')}: {result['oracle_success']:.3f} vs "
             f"{result['single_success']:.3f}, headroom {d:+.3f} [{lo:+.3f}, {hi:+.3f}] "
             "(paired bootstrap within cells).", "",
             "| cell | oracle's pick | its successes in the deciding round(s) | oracle | "
             "single constant | "
             "headroom |", "|---|---|---:|---:|---:|---:|"]
    for c, t in result["cells"].items():
        lines.append(f"| {md_cell(c)} | {t['pick']} | {t['searched']} | "
                     f"{t['oracle']}/{t['n']} | "
                     f"{t['single']}/{t['n']} | {t['oracle'] - t['single']:+d} |")
    if result.get("ambiguous_cells"):
        lines += ["", "Known as counts only (the rebuilt pick may not be the original; intervals "
                  "are the widest over every placement of the count): " + ", ".join(
                      f"{md_cell(c)} ({k}/{result['cells'][c]['n']})"
                      for c, k in result["ambiguous_cells"].items()) + "."]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(exit_on_interrupt(main, "oracle",
                               "the finished rounds are in search.json: the same command resumes"))
