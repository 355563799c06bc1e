"""docs/FINDINGS.md and its figures from the numbers of vibrobed.studies.findings (the JSON file alone)."""

from __future__ import annotations

import math
from pathlib import Path

from vibrobed.studies.findings import NUMBERS, QUANTITIES, claims, conclusion, mass_balance
from vibrobed.studies.verdicts import SIGNIFICANCE, letters, pm, pval

FIGURES = ("findings_inside_outside.png", "findings_level.png", "findings_phases.png", "findings_force_flux.png")


def _s(stat: dict, digits: int) -> str:
    return pm(stat["mean"], stat["sem"], digits)


def _sorted(points: list[dict]) -> list[dict]:
    return sorted(points, key=lambda p: (p["omega"], -p["dc"], p["walls"]))


def draw(summary: dict, figures: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = summary["points"]
    omegas = sorted({p["omega"] for p in pts})
    walls = sorted({p["walls"] for p in pts})

    def save(fig, name):
        fig.tight_layout()
        fig.savefig(figures / name, dpi=100, metadata={"Software": None})
        plt.close(fig)

    def line(ax, sel, y, e, **kw):
        sel = sorted(sel, key=lambda p: p["dc"])
        ys = [y(p) if y(p) is not None else math.nan for p in sel]
        es = [e(p) if e(p) is not None else 0.0 for p in sel]
        ax.errorbar([p["dc"] for p in sel], ys, yerr=es, capsize=3, marker="o", ms=4, **kw)

    fig, axes = plt.subplots(len(omegas), 3, figsize=(12, 3.2 * len(omegas)), squeeze=False)
    for row, omega in zip(axes, omegas):
        for ax, q in zip(row, QUANTITIES):
            for k, w in enumerate(walls):
                sel = [p for p in pts if p["omega"] == omega and p["walls"] == w]
                for side, ls in (("inside", "-"), ("outside", "--")):
                    line(ax, sel, lambda p: p[f"{q}_{side}"]["mean"], lambda p: p[f"{q}_{side}"]["sem"],
                         color=f"C{k}", ls=ls, label=f"{w}, {side}")
            ax.set_title(f"{q.replace('_', ' ')}, ω = {omega:g}")
            ax.set_xlabel("D_c")
        row[0].legend(fontsize=7)
    save(fig, FIGURES[0])

    fig, axes = plt.subplots(1, len(omegas), figsize=(4 * len(omegas), 3.4), squeeze=False, sharey=True)
    for ax, omega in zip(axes[0], omegas):
        for k, w in enumerate(walls):
            line(ax, [p for p in pts if p["omega"] == omega and p["walls"] == w], lambda p: p["delta_z_mean"],
                 lambda p: p["delta_z_sem"], color=f"C{k}", label=f"{w} tube")
        ax.axhline(0, color="0.6", lw=0.8)
        ax.set_title(f"ω = {omega:g}")
        ax.set_xlabel("D_c")
    axes[0][0].set_ylabel("Δz (inside − outside), ± sem")
    axes[0][-1].legend(fontsize=7)
    save(fig, FIGURES[1])

    n = summary["phases"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    for ax, key, label in ((axes[0], "mouth_flux_up_phase", "net upward grains through the mouth, per period"),
                           (axes[1], "tube_force_z_inner_phase", "vertical force on the inner faces (up +)")):
        for k, p in enumerate(p for p in _sorted(pts) if p["dc"] == min(q["dc"] for q in pts)):
            ax.errorbar([j + 0.5 for j in range(n)], [s["mean"] if s["mean"] is not None else math.nan for s in p[key]],
                        yerr=[s["sem"] or 0.0 for s in p[key]], capsize=3, marker="o", ms=4,
                        color=f"C{k}", label=f"ω {p['omega']:g}, {p['walls']}")
        ax.axhline(0, color="0.6", lw=0.8)
        ax.set_xlabel(f"phase bin (of {n}; 0 starts at the vessel's mean position moving up)")
        ax.set_title(f"{label}, D_c = {min(q['dc'] for q in pts):g}", fontsize=9)
    axes[0].legend(fontsize=7)
    save(fig, FIGURES[2])

    # The friction force against D_c, and the upward push through the mouth against the level: the net per
    # period is fixed by mass balance, so the push is the largest phase bin's upward net.
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for k, omega in enumerate(omegas):
        for w, ls, marker in (("rough", "-", "o"), ("smooth", "--", "s")):
            sel = [p for p in pts if p["omega"] == omega and p["walls"] == w]
            line(axes[0], sel, lambda p: p["tube_force_z_inner"]["mean"], lambda p: p["tube_force_z_inner"]["sem"],
                 color=f"C{k}", ls=ls, label=f"ω {omega:g}, {w}")
            push = [max(p["mouth_flux_up_phase"], key=lambda s: s["mean"] if s["mean"] is not None else -1e300)
                    for p in sel]
            axes[1].errorbar([s["mean"] for s in push], [p["delta_z_mean"] for p in sel],
                             xerr=[s["sem"] or 0.0 for s in push], yerr=[p["delta_z_sem"] or 0.0 for p in sel],
                             fmt=marker, color=f"C{k}", mfc="none" if w == "smooth" else None,
                             label=f"ω {omega:g}, {w}")
    axes[0].axhline(0, color="0.6", lw=0.8)
    axes[0].set_xlabel("D_c")
    axes[0].set_title("vertical force on the inner faces (up +), ± sem", fontsize=9)
    axes[1].set_xlabel("upward grains through the mouth, strongest phase bin")
    axes[1].set_ylabel("Δz")
    axes[1].set_title("the upward push against the level inside", fontsize=9)
    axes[0].legend(fontsize=6, ncol=2)
    save(fig, FIGURES[3])
    return list(FIGURES)


def _verdict_row(v: dict) -> str:
    n = sum(1 for e in v["entries"] if math.isfinite(e["estimate"]))
    return (f"| {v['title']} | **{v['verdict']}** | {pm(v['combined'], v['combined_se'], 3)} | "
            f"{pval(v['combined_p'])} | {v['agree']} / {v['oppose']} ({n}) | {v['excluded']} |")


def render(summary: dict, figure_names: list[str]) -> str:
    pts = _sorted(summary["points"])
    r, c = summary["run"], summary["counts"]
    verdicts = claims(summary)
    balance = mass_balance(summary)
    flagged = [p for p in pts if p["flags"]]
    L = ["# Findings: the paper's closing conjecture", "",
         "<!-- Written by `python3 -m vibrobed.studies.findings ARCHIVE --docs docs` from the archive of "
         "campaigns/conjecture.toml; do not edit by hand (the test findings_current compares it with "
         f"docs/figures/{NUMBERS}). -->", "",
         "Maeno (1995, §V): convection pushes the material inside the tube up; friction with the tube keeps it "
         "from fluidising, so it stays denser, and the denser material is pushed down; hence a thinner tube, with "
         "more friction, has a lower level inside. The intervention: the same bed with a **rough** tube (columns "
         "of discs, the paper's) and a **smooth** one (flat columns, whose faces carry no vertical force; "
         "docs/SCENES.md `tube.walls`).", "",
         "## What was run", "",
         f"- Archive `{summary['archive']}` of `campaigns/conjecture.toml`, code {summary['git_commit'][:12]}: "
         f"{len(pts)} grid points (D_c × ω × rough/smooth at Γ {r['drive.gamma']}), "
         f"{c.get('done', 0)} done cases, {c.get('failed', 0)} failed. Cost on this 2-core machine: "
         f"{summary.get('wall_s', 0) / 60:.1f} min of wall time with {summary.get('workers', 1)} workers "
         f"({summary['case_s_total'] / 3600:.2f} case-hours), other work running beside it.",
         f"- Each case: {r['grains.count']} grains, pre-shaken {r['init.preshake_periods']} periods, then "
         f"{r['run.periods']} periods of which the first {r['run.transient_periods']} are transient; the bed "
         f"measurements (docs/MEASUREMENTS.md) in {summary['phases']} phases per period over the window.",
         "- Every number is a mean over replicas ± its standard error. Inside − outside is the difference within "
         "each replica, then averaged (paired); rough − smooth compares independent replica sets.", "",
         "## Is the data stationary?", "",
         f"- Grid points with a flag: {len(flagged)} of {len(pts)}"
         + (" (" + "; ".join(f"{_where_walls(p)}: {letters(p['flags'])}" for p in flagged) + ")" if flagged else "")
         + ". Flags F, D, M (failures, drift, memory; docs/STATISTICS.md §2) leave the point out of the verdicts; "
         "T (sem target missed at the replica limit) does not.",
         f"- Exchange through the mouth: if grains entered and left the tube only through its lower opening, "
         f"the net flux there would vanish in a stationary bed. It differs from zero at p < {SIGNIFICANCE} at "
         f"{len(balance['off'])} of {balance['points']} points"
         + (f" ({'; '.join(balance['off'])})" if balance["off"] else "")
         + f"; about {SIGNIFICANCE * balance['points']:.1f} would by chance. Where it does, either the level "
         "inside was still moving, or grains also pass over the tube's top (Hs + Hc = 150, above the vessel's "
         "rim): in this soft model a few grains are thrown far above the bed (a smooth-tube case with a "
         "snapshot every period, D_c 24, ω 3, seed 5, had grain centres up to z = 205 and grains crossing over "
         "the columns; docs/MEASUREMENTS.md §4).", "",
         "## The conjecture, link by link", "",
         f"Each link is tested at every grid point and over all of them by their inverse-variance combination; "
         f"significant means p < {SIGNIFICANCE} (module docstring of `vibrobed.studies.verdicts`).", "",
         "| claim | verdict | combined ± se | p | points for / against (of) | points left out |",
         "|---|---|---|---|---|---|"]
    L += [_verdict_row(v) for v in verdicts]
    L += ["", f"The conjecture is {conclusion(verdicts)}.", "", "Point by point:", ""]
    for v in verdicts:
        L.append(f"- *{v['title']}* ({v['meaning']}): " + "; ".join(
            f"{e['at']} {pm(e['estimate'], e['se'], 3)} (p {pval(e['p'])})" for e in v["entries"]) + ".")
    L += ["", "## Every grid point", "",
          "φ packing fraction, T granular temperature, p pressure (docs/MEASUREMENTS.md §2); F_z the vertical "
          "force of the grains on the tube's inner faces (positive up, §3), F_end on the columns' lower ends; "
          "flux the net upward grains through the mouth per period (§4).", "",
          "| D_c | ω | tube | Δz | φ in | φ out | T in | T out | p in | p out | F_z inner | F_end | flux | replicas | "
          "flags |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for p in pts:
        L.append(f"| {p['dc']:g} | {p['omega']:g} | {p['walls']} | {pm(p['delta_z_mean'], p['delta_z_sem'])} | "
                 + " | ".join(_s(p[f"{q}_{side}"], d) for q, d in zip(QUANTITIES, (3, 1, 1))
                              for side in ("inside", "outside"))
                 + f" | {_s(p['tube_force_z_inner'], 1)} | {_s(p['tube_force_z_end'], 0)} | "
                 f"{_s(p['mouth_flux_up'], 3)} | {p['done']}+{p['failed']}f | {letters(p['flags']) or '–'} |")
    L += ["", "## Figures", ""] + [f"![{n}](figures/{n})" for n in figure_names]
    L += ["", "## What this does not settle", "",
          "- The model has no tangential contact force (docs/MODEL.md): the rough tube's friction is the "
          "geometric interlocking of disc columns with the grains' ring discs. Real wall friction, and its "
          "coefficient, is not varied here.",
          "- A smooth tube changes more than friction: the flat column also packs grains differently against it. "
          "The intervention removes the vertical face force (F_z inner is zero for the smooth tube, as it must "
          "be) but is not a pure friction knob.",
          "- The net flux through the mouth is fixed by mass balance; the 'upward push by convection' shows only "
          "in its phase profile (the figure above), not in a period mean.", ""]
    return "\n".join(L)


def _where_walls(p: dict) -> str:
    return f"D_c {p['dc']:g}, ω {p['omega']:g}, {p['walls']}"
