"""Plots of a benchmark: a comparison chart, and for one episode per policy the gain schedule,
slope estimate and COG error over time, and a stick diagram."""

from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from biped_slope_env.env import GAIN_NAMES  # noqa: E402
from biped_slope_env.fileio import save_figure  # noqa: E402
from biped_slope_env.params import DEFAULT_PARAMS  # noqa: E402
from biped_slope_env.plots import stick_diagram  # noqa: E402
from biped_slope_env.simulation import EpisodeLog  # noqa: E402

__all__ = ["write_all", "comparison_chart", "ground_text"]

STICK_SPACING_M = 0.12  # the stick plot draws the robot each time its hip has advanced this far


def _save(fig, path: pathlib.Path) -> pathlib.Path:
    fig.tight_layout(rect=(0, 0.12 if fig.legends else 0, 1, 1))
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def comparison_chart(rows: list[dict]):
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    sets = list(dict.fromkeys(r["slope_set"] for r in rows))
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.4))
    width = 0.8 / len(policies)
    x = np.arange(len(sets))
    for k, p in enumerate(policies):
        get = {r["slope_set"]: r for r in rows if r["policy"] == p}
        rate = np.array([get[s]["success_rate"] for s in sets])
        lo = np.array([get[s]["success_ci95"][0] for s in sets])
        hi = np.array([get[s]["success_ci95"][1] for s in sets])
        off = x + (k - (len(policies) - 1) / 2) * width
        axes[0].bar(off, rate, width, yerr=[rate - lo, hi - rate], capsize=3, label=p)
        for ax, key in ((axes[1], "slope_error_deg"), (axes[2], "torso_rms_deg")):
            v = np.array([get[s][key] for s in sets])
            e = np.nan_to_num(np.array([get[s][f"{key}_ci95"] for s in sets]))
            # both are >= 0: the interval is clipped at zero, not drawn below it
            ax.bar(off, v, width, yerr=[np.minimum(e, v), e], capsize=3, label=p)
    for ax, title in zip(axes, ("success rate (95% CI)", "slope-estimate error [deg]",
                                "torso RMS [deg]"), strict=True):
        ax.set_xticks(x, sets, rotation=20)
        ax.set_title(title)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylim(0, 1.05)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(len(policies), 3), fontsize=8,
               frameon=False)
    fig.subplots_adjust(bottom=0.3)
    return fig


def _timeseries(name: str, rec: dict):
    s = rec["series"]
    t = np.asarray(s["t"])
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    hand = np.array([getattr(DEFAULT_PARAMS.gains, n) for n in GAIN_NAMES])
    gains = np.asarray(s["gains"]) / hand
    for i, n in enumerate(GAIN_NAMES):
        axes[0].plot(t, gains[:, i], label=n)
    axes[0].set_yscale("log")
    axes[0].set_ylabel("gain / hand-tuned")
    axes[0].legend(ncol=6, fontsize=8)
    axes[1].step(t, s["true_deg"], where="post", color="0.4", label="true (support foot)")
    axes[1].plot(t, s["estimate_deg"], color="C3", label="estimate")
    axes[1].set_ylabel("slope [deg]")
    axes[1].legend(fontsize=8)
    cog = 100 * np.asarray(s["cog_err_m"])
    axes[2].plot(t, cog[:, 0], label="COG x error")
    axes[2].plot(t, cog[:, 1], label="COG y error")
    axes[2].plot(t, s["torso_deg"], label="torso pitch [deg]", alpha=0.6)
    axes[2].set_ylabel("[cm] / [deg]")
    axes[2].set_xlabel("time [s]")
    axes[2].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_title(f"{name}: {rec['label']} (seed {rec['seed']})\n"
                      f"this episode's ground: {ground_text(rec['terrain'])}", fontsize=10)
    return fig


def ground_text(segments) -> str:
    """An episode's actual ground (its jittered segments), e.g. "flat, +7.31° from 0.23 m"."""
    if not segments:
        return "flat"
    return "flat, " + ", ".join(f"{a:+.2f}° from {x:.2f} m" for x, a in segments)


def write_all(rows: list[dict], recorded: dict, sets: dict, out: pathlib.Path) -> list:
    from biped_slope_env.terrain import Terrain

    out = pathlib.Path(out)
    paths = [_save(comparison_chart(rows), out / "comparison.png")]
    for name, rec in recorded.items():
        safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in name)
        paths.append(_save(_timeseries(name, rec), out / f"timeseries_{safe}.png"))
        log = EpisodeLog(t=rec["series"]["t"], sticks=[np.asarray(p) for p in rec["sticks"]])
        fig = stick_diagram(log, Terrain(rec["terrain"]), spacing_m=STICK_SPACING_M)
        fig.axes[0].set_title(f"{name}: {ground_text(rec['terrain'])} (solid: left leg, "
                              "dashed: right; colour: time)", fontsize=10)
        paths.append(_save(fig, out / f"stick_{safe}.png"))
    return paths
