"""Benchmark policies against the hand-tuned controller over slope sets, on identical episodes.

    python evaluate.py --policy baseline --policy constant:models/contenders/constant_strat.json \\
        --policy models/ppo --slope-set val --workers 2 --out results/val

Policies (--policy, repeatable; the first is the one under test, compared with every other):
  baseline              the hand-tuned gains (the zero action)
  constant:PATH         a fixed residual action from a JSON file (models/contenders/)
  schedule:PATH         gains interpolated over what the controller knows (its T, slope
                        estimate, DOB) from a JSON table, e.g. models/contenders/rule_T2.json
  PATH                  a train.py run folder or an SB3 model .zip (its statistics, base gains
                        and observation settings come with it; loading unpickles: trust it)
  sweep:DIR             every trial of a sweep gathered by sweep.py

Ground (--slope-set and --terrain, repeatable; default: paper): the named sets (flat, paper,
uphill, downhill, mixed, steep, test, train, hard), whose episodes each draw their own
nuisances (slope start +-2 cm, angle +-0.5 deg, friction 0.8-1.2; --exact walks the grounds as
given), a custom ground "x_start:angle_deg,...", or a fixed stratified suite (val, val_changing,
dev, heldout: defined by their own seeds; --episodes, --seed, --exact and --steps do not apply
to them; heldout walks every episode as its nuisance variants, scored together, and only
with --final, once per policy: the held-out ledger, docs/data/heldout_walks.json, records each
walk and refuses a policy that has one).
--condition NAME=VALUE fixes a task condition for every episode. docs/benchmark.md describes
the suites and the statistics.

Written to --out (each file atomically): results.json, results.csv and results.md (success
rates with intervals, the other metrics with theirs, paired comparisons against the first
policy, per-cell tables on the stratified suites), episodes.json (every episode), manifest.json
(command, versions, commit, date), plots (not with --no-plots) and episode.mp4 (--video).
Progress: a bar on a terminal; in a log file, a line a minute on stderr. Ctrl-C (or SIGTERM)
stops the workers, keeps the finished episodes in episodes.partial.json and exits 130; the same
command with --resume runs only the episodes left, with results identical, episode for episode,
to a walk never interrupted (a resumed --final walk says so in the ledger).
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np

from agents.policies import (
    PolicyError,
    expand_specs,
    policy_fingerprint,
    policy_name,
    run_job,
    what_walks,
)
from biped_slope_env.benchmark import (
    EpisodeSpec,
    add_paired,
    aggregate,
    console_table,
    perturbed,
    suite,
    write_results,
)
from biped_slope_env.benchmark.ledger import (
    check_outcomes,
    earlier_walk,
    keep_outcomes,
    read_ledger,
    record_walks,
    start_walks,
)
from biped_slope_env.benchmark.partial import (
    PARTIAL_NAME,
    load_partial,
    save_partial,
    walk_key,
)
from biped_slope_env.benchmark.report import git_commit, plural
from biped_slope_env.benchmark.suites import (
    STRATIFIED,
    course_reach_m,
    unreached_segments,
    with_conditions,
    with_course,
)
from biped_slope_env.env import CONDITIONS, check_condition
from biped_slope_env.fileio import atomic_path
from biped_slope_env.terrain import parse_terrain
from biped_slope_env.workers import (
    Interrupted,
    interrupts_raise,
    map_jobs,
    progress_bar,
    ray_cluster,
)

DEFAULT_STEPS = 10  # the env's course_steps
# every policy's walk of heldout (biped_slope_env.benchmark.ledger)
LEDGER = pathlib.Path(__file__).resolve().parent / "docs" / "data" / "heldout_walks.json"


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--policy", action="append", default=None,
                    help="baseline, constant:PATH, schedule:PATH, a train.py run folder or SB3 "
                         "model .zip, or sweep:DIR (every trial of a sweep); repeatable, the "
                         "first is compared with every other (default: baseline)")
    ap.add_argument("--slope-set", action="append", default=None,
                    help="a named slope set (repeatable; default: paper)")
    ap.add_argument("--terrain", action="append", default=None,
                    help='a custom ground "x_start:angle_deg,..." (repeatable)')
    ap.add_argument("--episodes", type=int, default=None,
                    help="episodes per slope set (default: 12; 1 for paper, flat and custom "
                         "grounds with --exact)")
    ap.add_argument("--steps", type=int, default=DEFAULT_STEPS,
                    help="course length in steps: an episode succeeds when it lands this many "
                         "without falling (default: %(default)s, about 1.0 m)")
    ap.add_argument("--condition", action="append", default=None, metavar="NAME=VALUE",
                    help="fix a task condition for every episode, e.g. step_period_s=1.2 or "
                         "payload_kg=3 (repeatable; names: "
                         + ", ".join(CONDITIONS) + "); it overrides a set's own")
    ap.add_argument("--exact", action="store_true",
                    help="walk the named terrains exactly, without the per-episode nuisances "
                         "(terrain jitter and friction; benchmark.PERTURBATION) that make "
                         "repeated episodes independent draws")
    ap.add_argument("--seed", type=int, default=0, help="seed of the episodes (default: 0)")
    ap.add_argument("--out", default="results", help="output folder (default: %(default)s)")
    ap.add_argument("--workers", type=int, default=1,
                    help="parallel processes, each loading the policies itself (default: 1)")
    ap.add_argument("--address", default=None, metavar="ADDR",
                    help="run the episodes as Ray tasks on an existing cluster (e.g. "
                         "HEAD_IP:6379, or auto); the results are episode for episode those of "
                         "--workers N. Needs the sweep extra (Ray), and the project installed "
                         "on every node")
    ap.add_argument("--video", action="store_true",
                    help="write episode.mp4 of the first episode of the first policy "
                         "(headless: set MUJOCO_GL=egl)")
    ap.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    ap.add_argument("--resume", action="store_true",
                    help="continue the interrupted walk in --out from its episodes.partial.json "
                         "(the same command otherwise: other policies, episodes or model files "
                         "are refused)")
    ap.add_argument("--final", action="store_true",
                    help="the policies are final: needed to walk heldout, which is walked once "
                         "per shipped policy (recorded in manifest.json and the ledger)")
    ap.add_argument("--ledger", default=str(LEDGER), metavar="PATH",
                    help="the held-out ledger: every policy's walk of heldout, by a fingerprint "
                         "of its files; a policy with a complete walk there is refused "
                         "(default: %(default)s)")
    args = ap.parse_args(argv)
    if "heldout" in (args.slope_set or []) and not args.final:
        ap.error("heldout is walked once, by final policies: pass --final (develop on val or "
                 "dev)")
    if args.episodes is not None and args.episodes < 1:
        ap.error("--episodes must be >= 1")
    if not 1 <= args.steps <= 100:
        ap.error("--steps must be in [1, 100]")
    if args.workers < 1:
        ap.error("--workers must be >= 1")
    return args


def build_sets(args) -> list[tuple[str, list[EpisodeSpec]]]:
    """The named sets and custom grounds of the command line, as seeded episode lists."""
    sets = []
    names = args.slope_set or ([] if args.terrain else ["paper"])
    single = args.exact  # exact grounds repeat identically: one episode says it all
    for name in names:
        n = args.episodes or (1 if single and name in ("paper", "flat") else 12)
        sets.append((name, suite(name, n, args.seed, perturb=not args.exact)))
    for text in args.terrain or []:
        terrain = parse_terrain(text)
        n = args.episodes or (1 if single else 12)
        rng = np.random.default_rng(args.seed)
        specs = [EpisodeSpec(terrain, {}, int(s), text) for s in rng.integers(0, 2**31 - 1, n)]
        if not args.exact:
            specs = [perturbed(spec, rng) for spec in specs]
        sets.append((f"terrain:{text}", specs))
    if args.steps != DEFAULT_STEPS:  # fixed suites keep their own course length
        sets = [(name, specs if name in STRATIFIED else [with_course(s, args.steps)
                                                        for s in specs])
                for name, specs in sets]
    fixed = parse_conditions(args.condition or [])
    if fixed:
        sets = [(name, [with_conditions(s, fixed) for s in specs]) for name, specs in sets]
    return sets


def parse_conditions(items: list[str]) -> dict[str, float]:
    """``["payload_kg=3", ...]`` as {name: value}, checked as the env checks them."""
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--condition {item!r}: expected NAME=VALUE, e.g. payload_kg=3")
        try:
            number = float(value)
        except ValueError:
            raise ValueError(f"--condition {item!r}: {value!r} is not a number") from None
        out[name.strip()] = check_condition(name.strip(), number)
    return out


def fixed_suite_warnings(args) -> list[str]:
    """One line per option that a fixed suite ignores (its episodes are defined by its seeds)."""
    fixed = [name for name in args.slope_set or [] if name in STRATIFIED]
    given = [flag for flag, on in (("--episodes", args.episodes is not None),
                                   ("--seed", args.seed != 0), ("--exact", args.exact),
                                   ("--steps", args.steps != DEFAULT_STEPS)) if on]
    return [f"warning: {', '.join(given)} do{'es' if len(given) == 1 else ''} not apply to "
            f"the fixed suite {name}: it walks its {len(suite(name, 1))} episodes as defined"
            for name in fixed if given]


def course_warnings(args) -> list[str]:
    """One line per custom-ground segment that the course ends before."""
    lines = []
    for text in args.terrain or []:
        for x, a, need in unreached_segments(parse_terrain(text), args.steps):
            lines.append(f"warning: in --terrain {text!r} the {a:g} deg segment from {x:g} m "
                         f"starts beyond what a {args.steps}-step course reaches (about "
                         f"{course_reach_m(args.steps):.1f} m): it is never walked; pass "
                         f"--steps {need} or more")
    return lines


def check_rendering() -> None:
    """Render one frame now, so that a machine without OpenGL fails before any episode runs."""
    import gymnasium as gym

    import biped_slope_env  # noqa: F401

    env = gym.make("BipedSlope-v0", render_mode="rgb_array", width=64, height=48)
    try:
        env.reset(seed=0)
        env.render()
    finally:
        env.close()


def main(argv=None) -> int:
    args = parse_args(argv)
    from rich.console import Console
    from rich.markup import escape

    from biped_slope_env.controller import compile_notice

    # on a terminal rich fits the table to it; in a log file it would squash it to 80 columns
    console = Console() if sys.stdout.isatty() else Console(width=160)
    try:
        specs = expand_specs(args.policy or ["baseline"])
        names = [policy_name(s) for s in specs]  # fail fast, before any episode runs
        for i, name in enumerate(names):
            if name in names[:i]:
                raise ValueError(f"--policy {specs[names.index(name)]} and {specs[i]} are both "
                                 f"named {name}: walk them in separate runs, or rename a folder")
        sets = build_sets(args)
        heldout = []  # (spec, name, fingerprint) of each policy, when heldout is walked
        if "heldout" in dict(sets):
            heldout = [(spec, name, policy_fingerprint(spec))
                       for spec, name in zip(specs, names, strict=True)]
        check_ledger(args.ledger, heldout)
        if heldout:
            check_outcomes(args.ledger, [name for _, name, _ in heldout])
        if args.video:
            check_rendering()
    except (PolicyError, ValueError, RuntimeError) as e:
        print(f"error: {e}", file=sys.stderr)  # one line, unwrapped
        return 2
    walks = [line for line in map(what_walks, specs) if line]
    for line in walks + course_warnings(args) + fixed_suite_warnings(args):
        print(line, file=sys.stderr)
    compile_notice()
    jobs = [(p, set_name, i, ep) for p in specs for set_name, eps in sets
            for i, ep in enumerate(eps)]
    first = (specs[0], sets[0][0], 0)
    work = [(p, ep, not args.no_plots and i == 0, args.video and (p, s, i) == first)
            for p, s, i, ep in jobs]
    out = pathlib.Path(args.out)
    cluster = None
    if args.address:
        try:
            cluster = ray_cluster(args.address)
        except ModuleNotFoundError:
            print("error: --address needs Ray: pip install -e '.[sweep]'", file=sys.stderr)
            return 2
        except Exception as e:  # noqa: BLE001  (Ray's many ways of not finding a cluster)
            print(f"error: --address {args.address}: no Ray cluster there "
                  f"({str(e).splitlines()[0] if str(e) else type(e).__name__})", file=sys.stderr)
            return 2
    fingerprints = {spec: fp for spec, _, fp in heldout}
    fingerprints.update({spec: policy_fingerprint(spec) for spec in specs
                         if spec not in fingerprints})
    key = walk_key(work, fingerprints)
    done, resumed_from = {}, None
    if args.resume:
        try:
            done, resumed_from = load_partial(out, key, {i for i, w in enumerate(work) if w[3]})
        except ValueError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        print(f"resuming: {len(done)} of {len(work)} episodes done, {len(work) - len(done)} "
              "to run", file=sys.stderr)
    commit, started = git_commit(), None  # the code that walks, named before it walks
    if heldout:
        started = start_walks(args.ledger, _walks(heldout, [], resumed_from), commit=commit,
                              out=str(out))
    todo = [i for i in range(len(work)) if i not in done]
    with progress_bar(len(work), "episodes") as bar, interrupts_raise():
        bar.update(len(done))
        try:
            for i, rec in zip(todo, map_jobs(run_job, [work[i] for i in todo], args.workers,
                                             progress=bar.update, address=args.address),
                              strict=True):
                done[i] = rec
        except Interrupted as e:
            bar.close()
            done.update({todo[j]: rec for j, rec in e.done.items()})
            print(f"interrupted: {_save_partial(out, key, jobs, names, specs, done, started)}",
                  file=sys.stderr)
            if heldout:
                record_walks(args.ledger, _walks(heldout, [(jobs[i], rec) for i, rec in
                                                           done.items()], resumed_from),
                             commit=commit, out=str(out), status="interrupted", started=started)
            return 130
    records = [done[i] for i in range(len(work))]
    out.mkdir(parents=True, exist_ok=True)
    written, rows, per_episode, recorded = [], [], [], {}
    for (p, set_name, _, _), rec in zip(jobs, records, strict=True):
        name = names[specs.index(p)]
        if "series" in rec:
            recorded.setdefault(name, rec)
        if "frames" in rec:
            written.append(_write_video(out / "episode.mp4", rec.pop("frames"),
                                        rec.pop("video_fps")))
        per_episode.append({"policy": name, "slope_set": set_name,
                            **{k: v for k, v in rec.items() if k not in ("series", "sticks")}})
    for p, name in zip(specs, names, strict=True):
        for set_name, _ in sets:
            recs = [r for (pp, s, _, _), r in zip(jobs, records, strict=True)
                    if pp == p and s == set_name]
            rows.append(aggregate(name, set_name, recs))
    for row in rows:
        row["records"] = [e for e in per_episode
                          if e["policy"] == row["policy"] and e["slope_set"] == row["slope_set"]]
    add_paired(rows)
    console.print(console_table(rows, f"{plural(len(per_episode), 'episode')}, seed {args.seed}"))
    if not args.no_plots:
        from biped_slope_env import eval_plots

        written += eval_plots.write_all(rows, recorded, dict(sets), out)
    argv_used = ["evaluate.py", *(sys.argv[1:] if argv is None else argv)]
    written = write_results(out, rows, per_episode, argv_used, args.seed, written,
                            cluster=cluster) + written
    if heldout:
        record_walks(args.ledger, _walks(heldout, list(zip(jobs, records, strict=True)),
                                         resumed_from),
                     commit=commit, out=str(out), status="complete", started=started)
        written += [pathlib.Path(args.ledger), keep_outcomes(args.ledger, per_episode)]
    (out / PARTIAL_NAME).unlink(missing_ok=True)  # the walk is whole: nothing left to resume
    console.print("wrote " + ", ".join(escape(str(p)) for p in written))
    return 0


def check_ledger(ledger: str, heldout: list[tuple[str, str, str]]) -> None:
    """Refuse, in one line, a policy of ``heldout`` ((spec, name, fingerprint) each) whose
    fingerprint has a complete walk of heldout in the ledger."""
    walks = read_ledger(ledger) if heldout else []
    for spec, name, fingerprint in heldout:
        walk = earlier_walk(walks, fingerprint)
        if walk is not None:
            raise ValueError(f"--policy {spec} ({name}) walked heldout on {walk['date']} at "
                             f"commit {walk['commit']} as {walk['policy']} (results in "
                             f"{walk['out']}, recorded in {ledger}): heldout is walked once "
                             "per policy")


def _walks(heldout, done, resumed_from: str | None = None) -> list[dict]:
    """The ledger's entries of a walk: per policy its heldout episodes run and walked, from
    ``done``, a list of ((spec, set, index, episode), record); a resumed walk names the date of
    the interrupted one it continues."""
    out = []
    for spec, name, fingerprint in heldout:
        recs = [rec for (p, s, _, _), rec in done if p == spec and s == "heldout"]
        out.append({"policy": name, "spec": spec, "fingerprint": fingerprint,
                    "episodes": len(recs), "successes": int(sum(r["success"] for r in recs)),
                    **({"resumed_from": resumed_from} if resumed_from else {})})
    return out


def _save_partial(out: pathlib.Path, key: str, jobs, names, specs, done: dict,
                  started: str | None) -> str:
    """The finished episodes of an interrupted walk, to ``episodes.partial.json``; what was
    done, in one line."""
    if not done:
        return f"0 of {len(jobs)} episodes done; nothing written"
    rows = {i: {"policy": names[specs.index(jobs[i][0])], "slope_set": jobs[i][1], **rec}
            for i, rec in done.items()}
    path = save_partial(out, key, rows, len(jobs), started)
    return (f"{len(done)} of {len(jobs)} episodes done, written to {path}; the same command "
            "with --resume runs the rest")


def _write_video(path: pathlib.Path, frames, fps: float) -> pathlib.Path:
    import imageio.v2 as imageio

    # H.264 in yuv420p wants even sizes: cropped to them here, so that imageio does not resize
    # each frame to its macro block (and warn about it)
    frames = [f[: f.shape[0] // 2 * 2, : f.shape[1] // 2 * 2] for f in frames]
    with atomic_path(path, suffix=".mp4") as tmp:
        imageio.mimsave(tmp, frames, fps=fps, macro_block_size=1)
    return path


if __name__ == "__main__":
    sys.exit(main())
