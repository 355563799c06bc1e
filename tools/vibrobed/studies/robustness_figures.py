"""Figures of the stiffness study (docs/ROBUSTNESS.md): observables, model
limits and cost against the stiffness scale s, one line per physics point,
error bars the sem over replicas."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..figures.common import setup_matplotlib
from .robustness_data import Group, points, scales


def _label(p: tuple[float, float, float]) -> str:
    return f"Γ {p[0]:g}, ω {p[1]:g}, Dc {p[2]:g}"


def _panel(ax, groups: list[Group], col: str, ylabel: str, scale: float = 1.0, log: bool = False,
           sem: bool = True, use_max: bool = False) -> None:
    for k, p in enumerate(points(groups)):
        mine = [g for g in groups if (g.gamma, g.omega, g.dc) == p and g.n]
        if not mine:
            continue
        s = np.array([g.s for g in mine])
        if use_max:
            y, e = np.array([g.max(col) for g in mine]), None
        else:
            stats = [g.stat(col) for g in mine]
            y = np.array([m for m, _, _ in stats])
            e = np.array([x if math.isfinite(x) else 0.0 for _, x, _ in stats]) if sem else None
        shift = 1.0 + 0.04 * (k - 2)  # spread the points of one s apart
        ax.errorbar(s * shift, y * scale, yerr=None if e is None else e * scale, marker="o", ms=3, capsize=2,
                    label=_label(p))
    ax.set_xscale("log", base=2)
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("stiffness scale s")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)


def _save(plt, fig, axes, title: str, path: Path) -> Path:
    axes[0].legend(loc="best")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def observables(groups: list[Group], out: Path) -> Path:
    plt = setup_matplotlib()
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.4))
    _panel(axes[0], groups, "delta_z_mean", "Δz (mean ± sem)")
    axes[0].axhline(0, color="k", lw=0.5)
    _panel(axes[1], groups, "excess", "I − noise floor (grains)")
    axes[1].axhline(0, color="k", lw=0.5)
    _panel(axes[2], groups, "ratio", "I / noise floor")
    axes[2].axhline(1, color="k", lw=0.5)
    return _save(plt, fig, axes, "Observables against stiffness (sem over replicas)", out / "robustness_observables.png")


def limits(groups: list[Group], out: Path) -> Path:
    plt = setup_matplotlib()
    fig, axes = plt.subplots(1, 4, figsize=(13, 3.4))
    _panel(axes[0], groups, "overlap_cv", "max overlap centre–wall (of 4.5)", use_max=True, log=True)
    _panel(axes[1], groups, "max_spring_strain", "max internal spring strain", use_max=True, log=True)
    _panel(axes[2], groups, "folded_fraction", "folded grains (%)", scale=100.0)
    _panel(axes[3], groups, "contained_mean", "sub-particles held by the backstops")
    return _save(plt, fig, axes, "Where the soft model stops being granular (max over replicas; means ± sem)",
                 out / "robustness_limits.png")


def cost(groups: list[Group], out: Path) -> Path:
    plt = setup_matplotlib()
    fig, ax = plt.subplots(figsize=(4.6, 3.4))
    _panel(ax, groups, "wall_s", "wall time per case (s)", log=True)
    s = np.array(scales(groups))
    one = [g.mean("wall_s") for g in groups if g.s == s.min() and g.n]
    if one:
        ax.plot(s, np.nanmean(one) * np.sqrt(s / s.min()), "k--", lw=1, label="∝ √s")
    ax.legend(loc="best", fontsize=7)
    fig.tight_layout()
    path = out / "robustness_cost.png"
    fig.savefig(path)
    plt.close(fig)
    return path
