"""Figures in the paper's style from an ``EpisodeLog``: Figs 7, 9, 10 and 11.

All take a log recorded with ``run_episode(..., record_every=N)`` and return the figure;
``save_paper_figures`` writes the four PNGs.
"""

from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .fileio import save_figure  # noqa: E402
from .simulation import EpisodeLog  # noqa: E402
from .terrain import Terrain  # noqa: E402

__all__ = ["stick_diagram", "slope_estimate", "cog_tracking", "tip_tracking",
           "save_paper_figures"]

_LEG_L = [0, 2, 1, 0, 2, 3, 4, 5]  # toe-sole-heel-toe, then sole-ankle-knee-hip
_LEG_R = [11, 9, 10, 11, 9, 8, 7, 5]


def stick_diagram(log: EpisodeLog, terrain: Terrain, every_s: float = 1.5, ax=None,
                  spacing_m: float | None = None):
    """Fig. 7: the robot drawn every ``every_s`` seconds over the true ground, or (with
    ``spacing_m``) each time its hip has advanced that far, on a figure sized to the walk."""
    fig = None
    if spacing_m is None:
        t = np.asarray(log.t)
        idx = list(np.searchsorted(t, np.arange(t[0], t[-1], every_s)))
    else:
        hip = np.array([p[5, 0] for p in log.sticks])  # the torso's base: the hip
        idx, last = [0], hip[0]
        for i, x in enumerate(hip):
            if x - last >= spacing_m:
                idx.append(i)
                last = x
        idx.append(len(hip) - 1)
    x0 = min(p[:, 0].min() for p in log.sticks) - 0.1
    x1 = max(p[:, 0].max() for p in log.sticks) + 0.1
    xg = np.linspace(x0, x1, 400)
    zg = np.array([terrain.height(x) for x in xg])
    z0 = min(zg.min(), min(p[:, 1].min() for p in log.sticks)) - 0.05
    z1 = max(p[:, 1].max() for p in log.sticks) + 0.05
    if ax is None:
        width = 10.0 if spacing_m is None else min(14.0, max(6.0, 5.0 * (x1 - x0)))
        height = 3.6 if spacing_m is None else max(2.0, width * (z1 - z0) / (x1 - x0) + 0.9)
        fig, ax = plt.subplots(figsize=(width, height))
    cmap = plt.get_cmap("viridis")
    for n, i in enumerate(idx):
        p = log.sticks[i]
        c = cmap(n / max(1, len(idx) - 1))
        ax.plot(p[_LEG_L, 0], p[_LEG_L, 1], color=c, lw=1.0)
        ax.plot(p[_LEG_R, 0], p[_LEG_R, 1], color=c, lw=1.0, ls="--")
        ax.plot(p[[5, 6], 0], p[[5, 6], 1], color=c, lw=2.0)
    # the fill reaches just below the ground in view, not the lowest point of the whole terrain
    ax.fill_between(xg, zg, zg.min() - 0.05, color="0.8", zorder=0)
    ax.set_aspect("equal")
    ax.set_xlim(x0, x1)
    if spacing_m is not None:
        ax.set_ylim(z0, z1)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title("Stick diagram (solid: left leg, dashed: right leg; colour: time)")
    return fig or ax.figure


def slope_estimate(log: EpisodeLog, ax=None):
    """Fig. 9: the controller's estimate of the support plane against the true slope."""
    fig = None
    if ax is None:
        fig, ax = plt.subplots(figsize=(8, 3.2))
    ax.step(log.t, log.true_support_deg, where="post", color="0.4",
            label="true (under the support foot)")
    ax.plot(log.t, log.estimate_deg, color="C3", label="estimate θ_slope (Eq. 19)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("slope [deg]")
    ax.legend(loc="best")
    ax.grid(alpha=0.3)
    ax.set_title("Estimation of the slope angle")
    return fig or ax.figure


def _xy_tracking(t, response, target, kind: str, resp_label: str, target_label: str,
                 title: str, color: str):
    """Two stacked panels (x, y) of a response against its target."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 4.8), sharex=True)
    response, target = np.asarray(response, dtype=float), np.asarray(target, dtype=float)
    for k, (ax, name) in enumerate(zip(axes, ("x", "y"), strict=True)):
        ax.plot(t, target[:, k], color="0.4", ls="--", label=target_label.format(name))
        ax.plot(t, response[:, k], color=color, label=resp_label.format(name))
        ax.set_ylabel(f"{kind} {name} [m]")
        ax.grid(alpha=0.3)
        ax.legend(loc="best")
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(title)
    return fig


def cog_tracking(log: EpisodeLog):
    """Fig. 10: COG x and y (controller's frame) against their targets."""
    return _xy_tracking(log.t, log.cog, log.cog_target, "COG", "response s_{}",
                        "target s_{}^d", "Centre of gravity (support-foot frame)", "C0")


def tip_tracking(log: EpisodeLog):
    """Fig. 11: the swing tip against its reference (Eq. 2-3, 13-18, 20)."""
    return _xy_tracking(log.t, log.tip, log.tip_ref, "tip", "response {}^res",
                        "reference {}^ref",
                        "Tip position of the free swing leg (support-foot frame)", "C2")


def save_paper_figures(log: EpisodeLog, terrain: Terrain, out: str | pathlib.Path) -> list:
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, fig in (("fig7_stick_diagram.png", stick_diagram(log, terrain)),
                      ("fig9_slope_estimate.png", slope_estimate(log)),
                      ("fig10_cog.png", cog_tracking(log)),
                      ("fig11_tip.png", tip_tracking(log))):
        fig.tight_layout()
        path = save_figure(fig, out / name, dpi=120)
        plt.close(fig)
        written.append(path)
    return written
