"""A benchmark walk: every policy over every set, on the same seeded episodes, paired, written
to one folder (``evaluate.py`` is its command line; its help describes the policies, the sets
and the files).

``evaluate(EvaluateArgs(...))`` checks every policy and set before any episode runs, walks the
episodes here, on a pool (``--workers``) or on a Ray cluster (``--address``), keeps an
interrupted walk's episodes for ``resume``, enters a held-out walk in the ledger before its
first episode and ends its entry when it ends, and writes the results, tables and plots.
"""

from __future__ import annotations

import pathlib
import sys
from dataclasses import dataclass, field

import numpy as np

from agents.harness.ledger import (
    check_outcomes,
    earlier_walk,
    keep_outcomes,
    read_ledger,
    record_walks,
    start_walks,
)
from agents.harness.partial import (
    PARTIAL_NAME,
    load_partial,
    save_partial,
    walk_key,
)
from agents.harness.report import add_paired, console_table, git_commit, plural, write_results
from agents.harness.stats import aggregate
from agents.harness.workers import (
    Interrupted,
    interrupts_raise,
    map_jobs,
    progress_bar,
    ray_cluster,
)
from agents.policies import (
    PolicyError,
    expand_specs,
    policy_fingerprint,
    policy_name,
    run_job,
    what_walks,
)
from biped_slope_env.benchmark import EpisodeSpec, perturbed, suite
from biped_slope_env.benchmark.suites import (
    HELD_OUT,
    STRATIFIED,
    course_reach_m,
    unreached_segments,
    with_conditions,
    with_course,
)
from biped_slope_env.env import check_condition
from biped_slope_env.fileio import atomic_path
from biped_slope_env.terrain import parse_terrain

__all__ = ["EvaluateArgs", "evaluate", "build_sets", "parse_conditions", "fixed_suite_warnings",
           "course_warnings", "DEFAULT_STEPS", "LEDGER"]

DEFAULT_STEPS = 10  # the env's course_steps
# every policy's walk of a held-out suite (agents.harness.ledger)
LEDGER = pathlib.Path(__file__).resolve().parents[1] / "ledger" / "heldout_walks.json"

@dataclass
class EvaluateArgs:
    """What a benchmark walk is asked to do (``evaluate.py``'s flags, one field each)."""

    policy: list[str] | None = None
    """Policy specs; the first is compared with every other (None: the hand-tuned gains)."""
    slope_set: list[str] | None = None
    """Named sets and fixed suites (None: paper, unless ``terrain`` is given)."""
    terrain: list[str] | None = None
    """Custom grounds, ``"x_start:angle_deg,..."`` each."""
    episodes: int | None = None
    """Episodes per named set (None: 12; 1 for paper, flat and custom grounds with ``exact``)."""
    steps: int = DEFAULT_STEPS
    """Course length in steps (fixed suites keep their own)."""
    condition: list[str] | None = None
    """Task conditions fixed for every episode, ``NAME=VALUE`` each."""
    exact: bool = False
    """Walk the named grounds exactly, without the per-episode nuisances."""
    seed: int = 0
    """Seed of the episodes of named sets and custom grounds."""
    out: str = "results"
    """The output folder."""
    workers: int = 1
    """Parallel processes."""
    address: str | None = None
    """A Ray cluster to run the episodes on (None: this machine)."""
    video: bool = False
    """Write episode.mp4 of the first episode of the first policy."""
    no_plots: bool = False
    """Skip the PNG plots."""
    final: bool = False
    """The policies are final (needed to walk a held-out suite, ``suites.HELD_OUT``)."""
    ledger: str = str(LEDGER)
    """The held-out ledger."""
    resume: bool = False
    """Continue the interrupted walk in ``out``."""
    command: list[str] = field(default_factory=lambda: ["evaluate.py"])
    """The command line, recorded in manifest.json."""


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


def evaluate(args: EvaluateArgs) -> int:
    """Walk every policy over every set, paired, and write the results to ``args.out``: 0, 2
    (a one-line error before any episode), or 130 (interrupted: the finished episodes kept)."""
    held = [n for n in args.slope_set or [] if n in HELD_OUT]
    if held and not args.final:
        print(f"error: {held[0]} is walked once, by final policies: pass final=True "
              "(--final); develop on val, dev or dev2", file=sys.stderr)
        return 2
    if len(held) > 1:
        print(f"error: {' and '.join(held)} are held-out suites: walk one per run",
              file=sys.stderr)
        return 2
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
        heldout = []  # (spec, name, fingerprint) of each policy, when a held-out suite is walked
        suite_held = held[0] if held else None
        if held:
            heldout = [(spec, name, policy_fingerprint(spec))
                       for spec, name in zip(specs, names, strict=True)]
        check_ledger(args.ledger, heldout, suite_held)
        if heldout:
            check_outcomes(args.ledger, [name for _, name, _ in heldout], suite_held)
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
        started = start_walks(args.ledger, _walks(heldout, [], suite_held, resumed_from),
                              commit=commit, out=str(out))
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
                                                           done.items()], suite_held, resumed_from),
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
        from agents.harness import plots as eval_plots

        written += eval_plots.write_all(rows, recorded, dict(sets), out)
    written = write_results(out, rows, per_episode, args.command, args.seed, written,
                            cluster=cluster) + written
    if heldout:
        record_walks(args.ledger, _walks(heldout, list(zip(jobs, records, strict=True)),
                                         suite_held, resumed_from),
                     commit=commit, out=str(out), status="complete", started=started)
        written += [pathlib.Path(args.ledger), keep_outcomes(args.ledger, per_episode, suite_held)]
    (out / PARTIAL_NAME).unlink(missing_ok=True)  # the walk is whole: nothing left to resume
    console.print("wrote " + ", ".join(escape(str(p)) for p in written))
    return 0


def check_ledger(ledger: str, heldout: list[tuple[str, str, str]], suite: str | None) -> None:
    """Refuse, in one line, a policy of ``heldout`` ((spec, name, fingerprint) each) whose
    fingerprint has a complete walk of the held-out ``suite`` in the ledger."""
    walks = read_ledger(ledger) if heldout else []
    for spec, name, fingerprint in heldout:
        walk = earlier_walk(walks, fingerprint, suite)
        if walk is not None:
            raise ValueError(f"--policy {spec} ({name}) walked {suite} on {walk['date']} at "
                             f"commit {walk['commit']} as {walk['policy']} (results in "
                             f"{walk['out']}, recorded in {ledger}): {suite} is walked once "
                             "per policy")


def _walks(heldout, done, suite: str | None, resumed_from: str | None = None) -> list[dict]:
    """The ledger's entries of a walk: per policy its episodes of the held-out ``suite`` run
    and walked, from ``done``, a list of ((spec, set, index, episode), record); a resumed walk
    names the date of the interrupted one it continues."""
    out = []
    for spec, name, fingerprint in heldout:
        recs = [rec for (p, s, _, _), rec in done if p == spec and s == suite]
        out.append({"policy": name, "spec": spec, "fingerprint": fingerprint, "suite": suite,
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
