"""A benchmark's results as files and as a table on the terminal.

``write_results`` writes, atomically, into one folder:

    results.json    one row per (policy, set): the statistics, every episode's record and the
                    paired comparisons with every other policy on the same episodes
    results.csv     the same rows without the records: success rate with its 95% Wilson
                    interval (success_ci95_low, success_ci95_high), and each metric with the
                    half-width of its 95% t interval (<metric>_ci95)
    results.md      the rows and the paired comparisons as Markdown tables
    episodes.json   every episode: policy, set, terrain, conditions, seed and scores
    manifest.json   what produced them: command line, seed, package versions, git commit, date

Units are in the column names (``[m]``, ``[deg]``...); on the terminal they are escaped, since
rich would read ``[m]`` as markup and drop it.
"""

from __future__ import annotations

import csv
import datetime
import importlib.metadata
import io
import json
import os
import pathlib
import platform
import subprocess
import sys

import numpy as np

from biped_slope_env.fileio import atomic_write_text

from .stats import (
    METRICS,
    holm,
    paired_bootstrap_ci,
    paired_success,
    stratified_bootstrap_ci,
    unit_scores,
)

__all__ = ["RESULT_FILES", "add_paired", "paired_table", "cell_table", "markdown_table", "csv_text",
           "console_table", "package_versions", "git_commit", "manifest", "write_results"]

RESULT_FILES = ("results.json", "results.csv", "results.md", "episodes.json", "manifest.json")

# the distributions whose versions decide a result (those installed are recorded)
_DISTRIBUTIONS = ("biped-slope-env", "numpy", "scipy", "mujoco", "gymnasium", "numba",
                  "stable-baselines3", "torch")

# terminal columns: (header, row -> text)
_CONSOLE_COLUMNS = (
    ("policy", lambda r: r["policy"]),
    ("set", lambda r: r["slope_set"]),
    ("n", lambda r: str(r["episodes"])),
    ("success [95% CI]", lambda r: "{:.2f} [{:.2f}, {:.2f}]".format(r["success_rate"],
                                                                   *r["success_ci95"])),
    ("distance [m]", lambda r: f"{r['distance_m']:.2f}"),
    ("slope err [deg]", lambda r: f"{r['slope_error_deg']:.2f}"),
    ("COG RMS [cm]", lambda r: f"{100 * r['cog_rms_m']:.2f}"),
    ("torso RMS [deg]", lambda r: f"{r['torso_rms_deg']:.2f}"),
    ("energy [J]", lambda r: f"{r['energy_j']:.0f}"),
)


def add_paired(rows: list[dict]) -> None:
    """``paired``: each row's successes against every other policy's on the same episodes:
    won/lost episodes and the exact McNemar p, and the success difference with a paired
    bootstrap 95% interval (resampled within cells where the set has them, ``diff_ci95``). On
    a suite of nuisance variants the unit is the group (``stats.unit_scores``): its score is the
    fraction of its variants walked, and the intervals resample groups.

    Rows of a stratified suite (records with a ``cell``) also get ``success_strat_ci95``, the
    stratified bootstrap interval of the success rate, and ``cells``: {cell: [successes, n]}.
    """
    by_set: dict[str, list[dict]] = {}
    for r in rows:
        by_set.setdefault(r["slope_set"], []).append(r)
        ok, strata, _ = unit_scores(r["records"])
        if strata is not None:
            r["success_strat_ci95"] = list(stratified_bootstrap_ci(ok, strata)[1:])
            cells: dict[str, list[int]] = {}
            for e in r["records"]:
                c = cells.setdefault(e["cell"], [0, 0])
                c[0] += bool(e["success"])
                c[1] += 1
            r["cells"] = cells
    for group in by_set.values():
        for r in group:
            r["paired"] = {}
            for o in group:
                if o is r:
                    continue
                c = paired_success(r["records"], o["records"])
                mine, strata, _ = unit_scores(r["records"])
                c["diff"], lo, hi = paired_bootstrap_ci(mine, unit_scores(o["records"])[0],
                                                        strata)
                c["diff_ci95"] = [lo, hi]
                r["paired"][o["policy"]] = c


def plural(n: int, word: str) -> str:
    """``"1 episode"``, ``"2 episodes"``."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def paired_table(rows: list[dict]) -> str:
    """Paired comparisons (exact McNemar) of the first policy given against every other: the
    first policy minus each other one, its episodes won and lost."""
    if len({r["policy"] for r in rows}) < 2:
        return ""
    first = rows[0]["policy"]
    mine = {r["slope_set"]: r for r in rows if r["policy"] == first}
    others = [r for r in sorted(rows, key=lambda r: r["slope_set"]) if r["policy"] != first]
    adjusted = holm([r["paired"][first]["p_value"] for r in others])
    lines = [f"Paired, {first} against each policy (same episodes): the episodes {first} "
             f"won and lost, the success difference {first} minus it with its paired bootstrap "
             "95% interval (within cells on stratified suites), the exact McNemar p and that p "
             f"Holm-adjusted over the {plural(len(others), 'comparison')} of this table",
             "", f"| slope set | policy | won | lost | {first} minus it [95% CI] | p | "
             "p (Holm) |",
             "|---|---|---:|---:|---:|---:|---:|"]
    for r, p_adj in zip(others, adjusted, strict=True):
        c = mine[r["slope_set"]]["paired"][r["policy"]]
        lo, hi = c["diff_ci95"]
        lines.append(f"| {r['slope_set']} | {r['policy']} | {c['wins']} | {c['losses']} | "
                     f"{c['diff']:+.3f} [{lo:+.3f}, {hi:+.3f}] | {c['p_value']:.3f} | "
                     f"{p_adj:.3f} |")
    return "\n".join(lines) + "\n"


def md_cell(text: str) -> str:
    """Text for one Markdown table cell: a cell name's "|" escaped, or it splits the column."""
    return text.replace("|", "\\|")


def cell_table(rows: list[dict]) -> str:
    """Per-cell successes (k/n) of every policy on each stratified suite, after the same
    summed over each terrain family (and T band, payload band)."""
    out = []
    for set_name in dict.fromkeys(r["slope_set"] for r in rows if "cells" in r):
        group = [r for r in rows if r["slope_set"] == set_name and "cells" in r]
        out += [f"By terrain family, T band and payload band on {set_name} "
                "(successes / episodes; the cell counts summed):", "",
                "| stratum | " + " | ".join(r["policy"] for r in group) + " |",
                "|---|" + "---:|" * len(group)]
        for level in range(3):
            keys = list(dict.fromkeys(c.split("|")[level] for c in group[0]["cells"]
                                      if "|" in c))
            for key in keys:
                sums = [[sum(v[i] for c, v in r["cells"].items()
                             if "|" in c and c.split("|")[level] == key) for i in (0, 1)]
                        for r in group]
                out.append(f"| {key} | " + " | ".join("{}/{}".format(*x) for x in sums) + " |")
        out.append("")
    for set_name in dict.fromkeys(r["slope_set"] for r in rows if "cells" in r):
        group = [r for r in rows if r["slope_set"] == set_name and "cells" in r]
        names = list(dict.fromkeys(c for r in group for c in r["cells"]))
        out += [f"Per cell on {set_name} (successes / episodes):", "",
                "| cell | " + " | ".join(r["policy"] for r in group) + " |",
                "|---|" + "---:|" * len(group)]
        for c in names:
            out.append(f"| {md_cell(c)} | " + " | ".join(
                "{}/{}".format(*r["cells"].get(c, [0, 0])) for r in group) + " |")
        out.append("")
    return "\n".join(out)


def markdown_table(rows: list[dict]) -> str:
    """The results as a Markdown table (means with 95% half-widths)."""
    def pm(r, key, scale=1.0, fmt="{:.2f}"):
        half = r.get(f"{key}_ci95")
        v = fmt.format(scale * r[key])
        return v if half is None or not np.isfinite(half) else f"{v} ± {fmt.format(scale * half)}"

    lines = ["| slope set | policy | n | success [95% CI] | distance [m] | slope error [deg] | "
             "COG RMS [cm] | torso RMS [deg] | energy [J] |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in sorted(rows, key=lambda r: r["slope_set"]):
        lo, hi = r.get("success_strat_ci95", r["success_ci95"])  # stratified: by cell
        lines.append(f"| {r['slope_set']} | {r['policy']} | {r['episodes']} | "
                     f"{r['success_rate']:.2f} [{lo:.2f}, {hi:.2f}] | {pm(r, 'distance_m')} | "
                     f"{pm(r, 'slope_error_deg')} | {pm(r, 'cog_rms_m', 100)} | "
                     f"{pm(r, 'torso_rms_deg')} | {pm(r, 'energy_j', 1, '{:.0f}')} |")
    return "\n".join(lines) + "\n"


def csv_text(rows: list[dict]) -> str:
    """The rows as CSV: the success interval's bounds, and every metric with its half-width."""
    header = ["policy", "slope_set", "episodes", "success_rate", "success_ci95_low",
              "success_ci95_high"]
    for key in METRICS:
        header += [key, f"{key}_ci95"]
    buf = io.StringIO()
    writer = csv.writer(buf)
    writer.writerow(header)
    for r in rows:
        writer.writerow([r["policy"], r["slope_set"], r["episodes"], r["success_rate"],
                         *r["success_ci95"], *(r[k] for key in METRICS
                                               for k in (key, f"{key}_ci95"))])
    return buf.getvalue()


def console_table(rows: list[dict], title: str):
    """A rich table of the rows, its unit-bearing headers escaped (``[m]`` is not markup)."""
    from rich.markup import escape
    from rich.table import Table

    table = Table(title=escape(title))
    for header, _ in _CONSOLE_COLUMNS:
        table.add_column(escape(header), justify="right")
    for r in rows:
        table.add_row(*(escape(cell(r)) for _, cell in _CONSOLE_COLUMNS))
    return table


def package_versions() -> dict[str, str]:
    """Python's and the installed versions of the distributions that decide a result."""
    out = {"python": platform.python_version()}
    for dist in _DISTRIBUTIONS:
        try:
            out[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            pass
    return out


def git_commit(where: str | pathlib.Path | None = None) -> str | None:
    """The checkout's commit (``+dirty`` with uncommitted changes), or None outside git."""
    where = pathlib.Path(where or pathlib.Path(__file__).resolve().parent)
    try:
        head = subprocess.run(["git", "-C", str(where), "rev-parse", "HEAD"],
                              capture_output=True, text=True, timeout=10)
        if head.returncode != 0:
            return None
        dirty = subprocess.run(["git", "-C", str(where), "status", "--porcelain",
                                "--untracked-files=no"], capture_output=True, text=True,
                               timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("+dirty" if dirty else "")


def manifest(argv: list[str] | None, seed: int | None, files: list[str],
             cluster: dict | None = None) -> dict:
    """What produced a folder of results, for whoever reads it later (``cluster``: the Ray
    cluster the episodes ran on; None for this machine)."""
    argv = sys.argv if argv is None else argv
    return {"command": " ".join(argv), "argv": list(argv), "seed": seed,
            "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "git_commit": git_commit(), "versions": package_versions(), "files": files,
            "ran_on": cluster or {"machine": platform.node(), "cpus": os.cpu_count()}}


def write_results(out: str | pathlib.Path, rows: list[dict], per_episode: list[dict],
                  argv: list[str] | None = None, seed: int | None = None,
                  other_files: list[pathlib.Path] = (),
                  cluster: dict | None = None) -> list[pathlib.Path]:
    """Write ``RESULT_FILES`` into ``out``; return their paths, in that order.

    ``other_files`` (plots, a video) were written into ``out`` before; the manifest lists them.
    """
    out = pathlib.Path(out)
    paths = [out / name for name in RESULT_FILES]
    files = [*RESULT_FILES, *(pathlib.Path(f).name for f in other_files)]
    texts = (json.dumps(rows, indent=2, default=float), csv_text(rows),
             markdown_table(rows) + "\n" + paired_table(rows) + "\n" + cell_table(rows),
             json.dumps(per_episode, indent=2, default=float),
             json.dumps(manifest(argv, seed, files, cluster), indent=2))
    for path, text in zip(paths, texts, strict=True):
        atomic_write_text(path, text)
    return paths
