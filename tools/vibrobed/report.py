"""A self-contained HTML report of a vibrobed archive: DIR/index.html with
the figures beside it as PNGs (Δz, flow per Dc, time series, a snapshot when
the archive has them; laid out by the campaign's own axes), the aggregate table, data-quality notes, failures with
reasons, the runs and the provenance (git commit, campaign and scene text).
A partial archive (cases pending or running) gets a "PARTIAL" banner.

    vibrobed-report ARCHIVE [--out DIR] [--describe]
"""

from __future__ import annotations

import argparse
import html
import math
import os
import sys
import time
import traceback

import numpy as np

from . import __version__, cli
from . import archive as va
from .figures import delta_z as plot_delta_z
from .figures import flow as plot_flow
from .figures import series as plot_series
from .figures import snapshot as plot_snapshot
from .figures.common import describe_figure, print_description

CSS = """
body { font-family: sans-serif; max-width: 1200px; margin: 1.5em auto; padding: 0 1em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; margin-top: 1.6em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 3px 7px; text-align: right; }
th { background: #f0f0f0; } td.l, th.l { text-align: left; }
.banner { background: #b22222; color: white; font-size: 1.4em; font-weight: bold; padding: 0.6em 1em;
          border-radius: 4px; margin: 1em 0; }
.ok { background: #e8f4e8; padding: 0.4em 1em; border-radius: 4px; }
.warn { color: #8a4b00; } .bad { color: #b22222; }
pre { background: #f7f7f7; padding: 0.6em; overflow-x: auto; font-size: 0.8em; border: 1px solid #ddd; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.85em; color: #555; }
"""


def esc(v) -> str:
    return html.escape(str(v))


def when(t: float) -> str:
    if t is None or not np.isfinite(t):
        return "—"
    return time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime(t))


def table(header: list[str], rows: list[list], left: set[int] = frozenset()) -> str:
    out = ["<table><tr>" + "".join(f'<th class="{"l" if k in left else ""}">{esc(h)}</th>'
                                   for k, h in enumerate(header)) + "</tr>"]
    for row in rows:
        out.append("<tr>" + "".join(f'<td class="{"l" if k in left else ""}">{esc(v)}</td>'
                                    for k, v in enumerate(row)) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def noise_cells(agg: dict, g: int) -> list[str]:
    """I above its noise floor (docs/STATISTICS.md 6) and the model limits of grid point g."""
    floor, excess, sem = agg["I_noise_floor_mean"][g], agg["I_excess_mean"][g], agg["I_excess_sem"][g]
    if not np.isfinite(floor):
        return ["–", "–", "–", "–"]
    mark = " *" if np.isfinite(sem) and excess > 2 * sem else ""
    ratio = agg["I_mean"][g] / floor if floor > 0 else math.nan
    return [va.format_mean_sem(excess, sem, None, digits=3) + mark, va.format_number(ratio, 3),
            f"{100 * agg['folded_fraction_mean'][g]:.2f} %", va.format_number(agg["containment_per_period_mean"][g], 3)]


def quality_notes(a: va.Archive) -> list[tuple[str, str]]:
    """(class, text) notes about the done cases' data. A monitor column that
    the archive lacks (an older writer) gives no note, not an error."""
    notes = []
    done = a.done
    ids = np.flatnonzero(done)

    def column(name):
        return a.case(name) if f"cases/{name}" in a.h5 else None

    def cases(mask):
        c = np.flatnonzero(mask & done)
        s = ", ".join(str(int(x)) for x in c[:20])
        return f"{c.size} case(s): {s}{' …' if c.size > 20 else ''}"
    for col, what in (("delta_z_mean", "Δz mean"), ("I", "I"), ("delta_z_sem", "Δz sem within the run")):
        v = column(col)
        if v is None:
            continue
        bad = ~np.isfinite(v)
        if np.any(bad & done):
            cls = "warn" if col == "delta_z_sem" else "bad"
            extra = (" (the window is too short for a correlation-aware sem, docs/STATISTICS.md 1.1; the replicas' "
                     "spread still gives the grid point's error bar)") if col == "delta_z_sem" else \
                " (the case produced no value: it cannot enter the aggregates)"
            notes.append((cls, f"done cases with NaN {what}{extra}: {cases(bad)}"))
    strain = column("max_spring_strain")
    torn = a.scene_value("run.torn_strain", 0.5)
    if strain is not None and np.any((strain > 0.5) & done):
        notes.append(("warn", f"max internal spring strain > 0.5 (the first, uncalibrated 'torn' threshold of "
                              f"docs/MODEL.md §7.3; this scene fails a case above run.torn_strain = {torn}): "
                              f"{cases(strain > 0.5)}; worst {np.nanmax(strain[done]):.3f}"))
    out = column("max_grains_outside")
    if out is not None and np.any((out > 0) & done):
        notes.append(("bad", f"grains found outside the vessel: {cases(out > 0)}; max {int(np.max(out[done]))} "
                             "per case. Meaning: at some strobe a grain's centre was beyond a side wall or below the "
                             "bottom line. Beside a wall it is a leak (docs/MODEL.md §3): the escaped grain gains "
                             "energy from the plate and spoils that case's flow and Δz, so drop or rerun the case. "
                             "Below the bottom only, it is the soft plate giving way under the bed's weight "
                             "(docs/ACCURACY.md §5); one or two grains for a strobe are harmless, more mean the bed "
                             "sinks into the plate (compare max_overlap 'plate')."))
    below = column("max_below_bottom")
    if below is not None and np.any((below > 0) & done):
        notes.append(("warn", f"sub-particles below the bottom line: {cases(below > 0)}; max "
                              f"{int(np.max(below[done]))} per case. Meaning: a centre or ring disc was pressed "
                              "past the line z = 0 where the plate's penalty spring acts, i.e. a plate overlap larger "
                              "than the disc's own radius. It does not matter for Δz and I as long as the count is a "
                              "few discs of the bottom layer (normal at Γ 7 and for heavy beds, docs/ACCURACY.md §5); "
                              "a growing count means the plate is too soft for the drive."))
    modified = a.modified_cases()
    if modified:
        notes.append(("bad", f"case(s) modified by a physics override (rerun --set --allow-physics-change, the "
                             f"command is in the Runs table): {', '.join(map(str, modified[:20]))}. They are not the "
                             "campaign's own cases; their grid points carry the 'modified' flag."))
    folded = column("max_folded_grains")
    if folded is not None and np.any((folded > 0) & done):
        notes.append(("warn", f"folded grains (a ring disc pushed past its own centre; a limit of the soft model, "
                              f"docs/ACCURACY.md §5): {cases(folded > 0)}; max {int(np.max(folded[done]))} per case"))
    cont = column("containment_activations")
    if cont is not None and np.any((cont > 0) & done):
        notes.append(("warn", f"side containment was active (a deviation from the paper, docs/MODEL.md §3, "
                              f"counted): {cases(cont > 0)}; max {int(np.max(cont[done]))} sub-particle steps"))
    tun, mean_tun, wall = column("max_tunnelling"), column("mean_tunnelling"), column("wall_s")
    if ids.size and tun is not None and mean_tun is not None:
        notes.append(("", f"ring discs tunnelled into a foreign centre disc: max {int(np.max(tun[done]))} "
                          f"(mean over strobes up to {np.nanmax(mean_tun[done]):.1f}); "
                          "100–160 of 800 is normal at ω = 3 (docs/MODEL.md §7.3)"))
    if ids.size and wall is not None:
        notes.append(("", f"wall time per done case: {np.nanmin(wall[done]):.1f}–{np.nanmax(wall[done]):.1f} s, "
                          f"total {np.nansum(wall[done]):.0f} s"))
    return notes


def build(a: va.Archive, out_dir: str) -> dict:
    os.makedirs(out_dir, exist_ok=True)
    figures: list[dict] = []
    errors: list[str] = []
    import matplotlib.pyplot as plt

    def save(fig, name, caption):
        path = os.path.join(out_dir, name)
        fig.savefig(path)
        d = describe_figure(fig, path)
        d["caption"] = caption
        d["name"] = name
        figures.append(d)
        plt.close(fig)

    def attempt(label, fn):
        try:
            fn()
        except Exception as e:  # a broken figure must not hide the rest of the report
            errors.append(f"{label}: {type(e).__name__}: {e}")
            traceback.print_exc(file=sys.stderr)

    attempt("Δz figure", lambda: save(plot_delta_z.make_figure(a), "delta_z.png", plot_delta_z.caption(a)))

    def flows():
        for suffix, fig in plot_flow.make_figures(a):
            save(fig, f"flow_{suffix}.png",
                 f"Flow field ({suffix}): net face crossings per cell over the measurement window, mean over the "
                 "done replicas; I (mean ± sem over replicas) in each panel title.")
    attempt("flow figures", flows)

    def series():
        for k, fig in enumerate(plot_series.make_figures(a)):
            save(fig, f"series_p{k + 1}.png", "z_i, z_o and Δz at each strobe, every case; shaded: transient.")
    attempt("time series", series)

    if a.snapshot_frames > 0:
        def snap():
            try:
                case, frame = plot_snapshot.pick(a, None, None)
            except va.ArchiveError as e:
                errors.append(f"snapshot: {e}")
                return
            save(plot_snapshot.make_figure(a, case, frame), "snapshot.png",
                 f"Snapshot of case {case}, frame {frame}: grains as their five discs, velocity segments.")
        attempt("snapshot", snap)

    html_text = render(a, figures, errors)
    index = os.path.join(out_dir, "index.html")
    with open(index, "w", encoding="utf-8") as f:
        f.write(html_text)
    return {"html": index, "figures": figures, "errors": errors, "partial": a.partial,
            "banner": a.partial_label() if a.partial else ""}


def render(a: va.Archive, figures: list[dict], errors: list[str]) -> str:
    c = a.counts
    prov = a.provenance()
    agg = a.aggregates()
    p = []
    title = f"vibrobed campaign '{a.campaign_name}'"
    p.append(f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{esc(title)}</title>"
             f"<style>{CSS}</style></head><body>")
    p.append(f"<h1>{esc(title)}</h1>")
    if a.partial:
        p.append(f"<div class='banner'>{esc(a.partial_label())} "
                 f"({c['running']} running, {c['pending']} pending, {c['failed']} failed) — "
                 "figures and tables show the done cases only</div>")
    else:
        state = "complete" + (f", {c['failed']} failed" if c["failed"] else "")
        requested = a.n_cases - c.get("reserved", 0)
        p.append(f"<div class='ok'>{c['done']} of {requested} cases done ({esc(state)})</div>")
    n_flagged = int(np.count_nonzero(np.asarray(agg["flags"]) != 0))
    if n_flagged:
        names = sorted({n for g in range(a.grid_points) for n in va.aggregate_flag_names(int(agg["flags"][g]))})
        p.append(f"<div class='banner'>{n_flagged} of {a.grid_points} grid points flagged ({esc(', '.join(names))}): "
                 "see the checks under the aggregates</div>")
    axes = ", ".join(a.axes) if a.axes else "none (one grid point)"
    p.append(table(["archive", "schema", "cases", "grid points", "replicas", "axes", "campaign seed", "created"],
                   [[os.path.abspath(a.path), a.schema_version, a.n_cases, a.grid_points, a.replicas, axes,
                     a.campaign_seed, when(float(prov.get("created", "nan") or "nan"))]], left={0, 5}))
    p.append(table(["done", "failed", "running", "pending"], [[c["done"], c["failed"], c["running"], c["pending"]]]))

    # Aggregates.
    p.append("<h2>Aggregates per grid point</h2>")
    src = ("from /aggregates" if agg["source"] == "archive" else
           "computed here from the done cases (/aggregates not written yet or not matching the case rows)")
    p.append(f"<p>Mean ± standard error over the done replicas (n = replicas with a finite value); {esc(src)}.</p>")
    drive = a.grid_drive()
    header = ["grid"] + [va.AXIS_LABELS.get(k, k) for k in a.axes]
    if not a.axes:
        header += ["Γ", "ω", "Dc"]
    header += ["Δz mean ± sem (n)", "I mean ± sem (n)", "I − noise floor ± sem", "I / floor", "folded",
               "containment / period", "done/failed", "failure fraction", "non-stationary",
               "halves p (Δz)", "halves p (I)", "memory slope ± se (p)", "flags"]
    decisions = a.adaptive_decisions()
    if decisions is not None:
        header.append("adaptive decision")
    rows = []
    for g in range(a.grid_points):
        vals = [va.value_text(v) for v in a.grid_values(g).values()] if a.axes else \
            [va.format_number(drive[k][g]) for k in ("gamma", "omega", "dc")]
        slope = agg["memory_slope"][g]
        memory = (f"{slope:+.2f} ± {agg['memory_slope_se'][g]:.2f} (p {agg['memory_p'][g]:.2g})"
                  if np.isfinite(slope) else "–")
        bits = int(agg["flags"][g])
        row = [g] + vals + [
            va.format_mean_sem(agg["delta_z_mean"][g], agg["delta_z_sem"][g], int(agg["delta_z_n"][g])),
            va.format_mean_sem(agg["I_mean"][g], agg["I_sem"][g], int(agg["I_n"][g]), digits=4),
            *noise_cells(agg, g),
            f"{int(agg['done'][g])}/{int(agg['failed'][g])} of {int(agg['requested'][g])}",
            va.format_number(agg["failure_fraction"][g], 2), int(agg["nonstationary"][g]),
            va.format_number(agg["delta_z_halves_p"][g], 2), va.format_number(agg["I_halves_p"][g], 2), memory,
            ", ".join(va.aggregate_flag_names(bits)) or "none"]
        if decisions is not None:
            d = decisions[g]
            row.append("–" if d is None else f"{d['decision']} (round {d['round']}, {d['requested']} requested)")
        rows.append(row)
    p.append(table(header, rows))
    flagged = int(np.count_nonzero(np.asarray(agg["flags"]) != 0))
    n_points = a.grid_points
    by_flag = {name: int(np.count_nonzero(np.asarray(agg["flags"]).astype(int) & bit))
               for bit, name, _, _ in va.AGGREGATE_FLAGS}
    p.append("<p>Checks of every grid point (docs/STATISTICS.md 2); a flagged mean is not to be quoted without its "
             "flag:</p><ul>")
    for bit, name, _, meaning in va.AGGREGATE_FLAGS:
        p.append(f"<li><b>{esc(name)}</b> ({by_flag[name]} of {n_points}): {esc(meaning)}</li>")
    p.append("</ul>")
    p.append(f"<p class='{'warn' if by_flag['memory'] else ''}'>memory flagged at {by_flag['memory']} of {n_points} "
             f"grid points ({va.SIGNIFICANCE * n_points:.2g} expected by chance at p &lt; {va.SIGNIFICANCE}); drift "
             f"at {by_flag['drift']} (up to {2 * va.SIGNIFICANCE * n_points:.2g} by chance: two tests).</p>")

    nonstationary = a.nonstationary_cases()
    p.append("<h2>Stationarity of the cases</h2>")
    p.append("<p>Each done case's window is tested on its own (docs/STATISTICS.md 1): " + "; ".join(
        f"<b>{esc(name)}</b>: {esc(meaning)}" for _, name, meaning in va.STATIONARITY_FLAGS) +
        ". A flagged case still counts in the aggregates; its grid point's halves test says whether the "
        "replicas agree.</p>")
    if nonstationary:
        p.append(table(["case", "grid point", "replica", "flags", "drift z (Δz)", "drift z (I)"],
                       [[n["case"], n["grid"], n["replica"], ", ".join(n["flags"]),
                         va.format_number(n["delta_z_drift_z"], 3), va.format_number(n["I_period_drift_z"], 3)]
                        for n in nonstationary], left={1, 3}))
    else:
        p.append(f"<p>All {a.n_done} done cases are stationary.</p>")

    notes = quality_notes(a)
    if notes:
        p.append("<h2>Data quality (done cases)</h2><ul>")
        for cls, text in notes:
            p.append(f"<li class='{cls}'>{esc(text)}</li>")
        p.append("</ul>")

    # Figures.
    p.append("<h2>Figures</h2>")
    if errors:
        p.append("<ul>" + "".join(f"<li class='bad'>{esc(e)}</li>" for e in errors) + "</ul>")
    for fig in figures:
        p.append(f"<figure><img src='{esc(fig['name'])}' alt='{esc(fig['suptitle'])}'>"
                 f"<figcaption>{esc(fig['caption'])}</figcaption></figure>")

    # Failures and unfinished cases.
    p.append("<h2>Failures</h2>")
    fails = a.failures()
    if fails:
        p.append(table(["case", "grid point", "replica", "reason", "host", "rank", "fail step"],
                       [[f["case"], f["grid"], f["replica"], f["reason"] or "(no reason recorded)", f["host"],
                         f["rank"], f["fail_step"]] for f in fails], left={1, 3, 4}))
    else:
        p.append("<p>No case failed.</p>")
    unfinished = a.unfinished()
    if unfinished:
        p.append(f"<h2>Unfinished cases ({len(unfinished)})</h2>")
        p.append(table(["case", "status", "grid point", "replica", "reason"],
                       [[u["case"], u["status"], u["grid"], u["replica"], u["reason"]] for u in unfinished],
                       left={1, 2, 4}))
    attempts = a.attempts()
    odd = [t for t in attempts if t["outcome_name"] != "done"]
    p.append(f"<h2>Attempts</h2><p>{len(attempts)} attempt(s) recorded, {len(odd)} not done.</p>")
    if odd:
        p.append(table(["row", "case", "run", "outcome", "reason", "host", "rank", "start", "wall s"],
                       [[t["row"], t["case"], t["run"], t["outcome_name"], t["reason"], t["host"], t["worker_rank"],
                         when(t["start_time"]), f"{t['wall_s']:.1f}"] for t in odd], left={3, 4, 5}))

    # Runs and provenance.
    p.append("<h2>Runs (invocations)</h2>")
    p.append(table(["row", "kind", "command", "ranks", "start", "end", "exit code", "git commit"],
                   [[r["row"], r["kind"], r["command"], r["ranks"], when(r["start_time"]), when(r["end_time"]),
                     r["exit_code"], r["git_commit"]] for r in a.runs()], left={1, 2, 7}))
    p.append("<h2>Provenance</h2>")
    dirty = prov.get("git_dirty", "")
    p.append(table(["git commit", "dirty tree", "compiler", "MPI", "HDF5"],
                   [[prov.get("git_commit", "?"), {"1": "yes", "0": "no"}.get(dirty, dirty), prov.get("compiler", ""),
                     prov.get("mpi_version", ""), prov.get("hdf5_version", "")]], left={0, 2, 3, 4}))
    p.append("<h3>Campaign file</h3>")
    p.append(f"<pre>{esc(prov.get('campaign_text', '') or '(none: a single run)')}</pre>")
    p.append(f"<details><summary>Base scene file</summary><pre>{esc(prov.get('scene_text', ''))}</pre></details>")
    p.append(f"<p style='color:#777;font-size:0.8em'>generated {esc(when(time.time()))} by vibrobed-report {esc(__version__)}</p>")
    p.append("</body></html>")
    return "\n".join(p)


def main(argv=None, prog: str | None = None) -> int:
    p = argparse.ArgumentParser(prog=prog, description="HTML report of a vibrobed archive (DIR/index.html + PNGs).")
    p.add_argument("archive", help="vibrobed archive (.h5)")
    p.add_argument("--out", default=None, help="output directory (default: ARCHIVE without .h5 + _report)")
    p.add_argument("--describe", action="store_true", help="print a JSON description of the report on stdout")
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    args = p.parse_args(argv)
    a = cli.open_or_exit(args.archive)
    out = args.out or os.path.splitext(args.archive)[0] + "_report"
    if os.path.exists(out) and not os.path.isdir(out):
        a.close()
        cli.fail(f"'{out}' exists and is not a directory")
    with a:
        try:
            result = build(a, out)
        except OSError as e:
            cli.fail(f"cannot write the report to '{out}': {e.strerror or e}", code=1)
    if args.describe:
        print_description(result["figures"], html=result["html"], errors=result["errors"],
                          partial=result["partial"], banner=result["banner"])
    else:
        print(result["html"])
    return 1 if result["errors"] else 0
