"""The work-precision table and the figures of the accuracy study (docs/ACCURACY.md),
from the CSVs its measuring stages stored: the table and plot stages, and the
helpers both halves share. The measuring stages and the command line are in
vibrobed.studies.accuracy (`python3 -m vibrobed.studies.accuracy --stages table,plot`
redraws from the CSVs only)."""

from __future__ import annotations

import csv
import math
import os
import sys
from collections import defaultdict

import numpy as np

ROOT = os.getcwd()  # the source tree, for the paths the log shows; accuracy.main sets it

# Observables: Gamma 5, omega 3, Dc 30 (the scene's defaults), 20 periods (5 transient), seeds 1..N.
OBS_DTS = (0.008, 0.004, 0.002, 0.001, 0.00025)
OBS_PERIODS = 20
OBS_TRANSIENT = 5       # the paper scene's own transient (60) would not fit
OBS_REPLICAS = 8
REPLICA_COUNT = 16      # campaign replicas for the sem study
REPLICA_PERIODS = 40    # the paper protocol
REPLICA_TRANSIENT = 10

# Two-sided 95% Student t quantiles by degrees of freedom.
T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228,
       11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131, 16: 2.120, 17: 2.110, 18: 2.101, 19: 2.093,
       20: 2.086, 25: 2.060, 30: 2.042}

def t95(df: float) -> float:
    if not math.isfinite(df) or df <= 0:
        return float("nan")
    keys = sorted(T95)
    for k in keys:
        if df <= k:
            return T95[k]
    return 1.96


def mean_sem(values):
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], float)
    if len(v) == 0:
        return float("nan"), float("nan"), 0
    if len(v) == 1:
        return float(v[0]), float("nan"), 1
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(len(v))), len(v)


def log(msg: str) -> None:
    print(f"accuracy: {msg}", file=sys.stderr, flush=True)


def write_csv(path: str, rows: list[dict], fields: list[str] | None = None) -> None:
    fields = fields or list(rows[0].keys())
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    log(f"wrote {os.path.relpath(path, ROOT)} ({len(rows)} rows)")


def save_png(fig, directory: str, name: str) -> None:
    import matplotlib.pyplot as plt
    path = os.path.join(directory, name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    log(f"wrote {os.path.relpath(path, ROOT)}")


def read_csv(path: str) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def fnum(x) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")

# ---------------------------------------------------------------- the work-precision table

def summarise_observables(args) -> list[dict]:
    runs = read_csv(os.path.join(args.out, "observables_runs.csv"))
    groups = defaultdict(list)
    for r in runs:
        groups[(r["integrator"], fnum(r["dt_target"]))].append(r)
    # Reference: the smallest dt, both integrators pooled.
    dt_min = min(k[1] for k in groups)
    ref = [r for k, rs in groups.items() if k[1] == dt_min for r in rs if r["status"] == "done"]
    ref_dz = mean_sem(fnum(r["delta_z_mean"]) for r in ref)
    ref_i = mean_sem(fnum(r["I"]) for r in ref)
    out = []
    for (integrator, dt), rs in sorted(groups.items(), key=lambda kv: (kv[0][0], -kv[0][1])):
        done = [r for r in rs if r["status"] == "done"]
        dz = mean_sem(fnum(r["delta_z_mean"]) for r in done)
        ii = mean_sem(fnum(r["I"]) for r in done)
        er = mean_sem(fnum(r["energy_residual"]) for r in done)
        strain = max((fnum(r["max_spring_strain"]) for r in done), default=float("nan"))
        row = {"integrator": integrator, "dt_target": dt, "dt": fnum(rs[0]["dt"]), "replicas": len(rs),
               "done": len(done), "failed": len(rs) - len(done),
               "delta_z_mean": dz[0], "delta_z_sem": dz[1], "delta_z_ci95": t95(dz[2] - 1) * dz[1],
               "I_mean": ii[0], "I_sem": ii[1], "I_ci95": t95(ii[2] - 1) * ii[1],
               "energy_residual_mean": er[0], "energy_residual_max": max((fnum(r["energy_residual"]) for r in done),
                                                                         default=float("nan")),
               "max_spring_strain": strain,
               "cpu_s_per_case": float(np.mean([fnum(r["cpu_s"]) for r in rs])),
               "failures": "; ".join(sorted({r["reason"][:120] for r in rs if r["status"] != "done"}))}
        # Difference from the reference ensemble and its 95% CI (Welch).
        for name, m, ref_m in (("delta_z", dz, ref_dz), ("I", ii, ref_i)):
            diff = m[0] - ref_m[0]
            s2 = m[1] ** 2 + ref_m[1] ** 2
            df = s2 ** 2 / (m[1] ** 4 / max(m[2] - 1, 1) + ref_m[1] ** 4 / max(ref_m[2] - 1, 1)) if s2 > 0 else float("nan")
            row[f"{name}_diff"] = diff
            row[f"{name}_diff_ci95"] = t95(df) * math.sqrt(s2) if s2 > 0 else float("nan")
        row["reference"] = f"dt {dt_min:g}, both integrators pooled ({ref_dz[2]} runs)"
        out.append(row)
    write_csv(os.path.join(args.out, "observables.csv"), out)
    return out


# ---------------------------------------------------------------- replica count via a campaign
def cost_model(traj: list[dict]):
    """CPU seconds per period of the paper case at dt, per integrator: log-log interpolation of the bench runs."""
    pts = defaultdict(dict)
    for r in traj:
        if r["integrator"] in ("verlet", "gear"):
            c = fnum(r["cpu_s_per_period"])
            if math.isfinite(c) and c > 0:
                pts[r["integrator"]][fnum(r["dt"])] = c

    def cost(integrator: str, dt: float) -> float:
        p = pts.get(integrator) or pts["verlet"]
        xs = np.log(sorted(p))
        ys = np.log([p[k] for k in sorted(p)])
        if len(xs) < 2:
            return float("nan")
        lx = math.log(dt)
        k = int(np.clip(np.searchsorted(xs, lx), 1, len(xs) - 1))  # extrapolates linearly past the ends
        y = ys[k - 1] + (ys[k] - ys[k - 1]) * (lx - xs[k - 1]) / (xs[k] - xs[k - 1])
        return float(math.exp(y))

    return cost


def stage_table(args) -> list[dict]:
    contacts = read_csv(os.path.join(args.out, "contacts.csv"))
    traj = read_csv(os.path.join(args.out, "trajectory.csv"))
    obs = summarise_observables(args) if os.path.exists(os.path.join(args.out, "observables_runs.csv")) else []
    cost = cost_model(traj)
    rows = []

    def add(measure, integrator, dt, error, ci="", reference="", note="", steps=None):
        rows.append({"measure": measure, "integrator": integrator, "dt": f"{dt:.6g}",
                     "steps_per_period": steps if steps else round(2 * math.pi / 3 / dt),
                     "error": f"{error:.4e}" if math.isfinite(error) else "nan",
                     "error_ci95": f"{ci:.4e}" if isinstance(ci, float) and math.isfinite(ci) else "",
                     "cpu_s_per_period": f"{cost(integrator, dt):.4e}", "reference": reference, "note": note})

    for r in contacts:
        dt = fnum(r["dt"])
        t = r["target"]
        add(f"restitution_{t}", r["integrator"], dt, fnum(r["e_err_max"]), reference=f"analytic e = {r['e_ref']}",
            note="max |e - e_ref| over 32 contact starts within a step")
        add(f"contact_time_{t}", r["integrator"], dt, fnum(r["time_relerr_max"]),
            reference=f"analytic t_c = {r['time_ref']}", note="max relative error over 32 contact starts")
    for r in traj:
        if r["integrator"] not in ("verlet", "gear"):
            continue
        h = fnum(r["horizon_periods"])
        dt = fnum(r["dt"])
        fail = r.get("failure", "")
        add(f"trajectory_rms_{h:g}T", r["integrator"], dt, fnum(r["rms_dx"]), steps=int(r["steps_per_period"]),
            reference=f"Gear at dt {fnum(r['ref_dt']):.4g} (Verlet-Gear gap {fnum(r['ref_gap_rms']):.2e})",
            note=("FAILED: " + fail) if fail else "RMS over 1000 sub-particles, settled paper case G5 w3 Dc30 from t = 0")
        if h == max(fnum(x["horizon_periods"]) for x in traj):
            add(f"energy_residual_{h:g}T", r["integrator"], dt, fnum(r["energy_residual"]),
                steps=int(r["steps_per_period"]), reference="budget closes exactly",
                note=("FAILED: " + fail) if fail else "|budget drift| / energy turned over, as monitors.energy_residual")
    for r in obs:
        dt = fnum(r["dt"])
        n = r["done"]
        note = f"{n} replicas x {OBS_PERIODS} periods, G5 w3 Dc30"
        if r["failed"]:
            note += f"; {r['failed']} FAILED: {r['failures']}"
        add("delta_z_diff", r["integrator"], dt, abs(fnum(r["delta_z_diff"])), ci=fnum(r["delta_z_diff_ci95"]),
            reference=r["reference"], note=note + f"; delta z = {fnum(r['delta_z_mean']):.2f} +- "
                                                  f"{fnum(r['delta_z_ci95']):.2f} (95%)")
        add("I_reldiff", r["integrator"], dt, abs(fnum(r["I_diff"])) / fnum(r["I_mean"]),
            ci=fnum(r["I_diff_ci95"]) / fnum(r["I_mean"]), reference=r["reference"],
            note=note + f"; I = {fnum(r['I_mean']):.0f} +- {fnum(r['I_ci95']):.0f} (95%)")
        add(f"energy_residual_{OBS_PERIODS}T", r["integrator"], dt, fnum(r["energy_residual_mean"]),
            reference="budget closes exactly", note=note + " (mean over replicas)")
    write_csv(os.path.join(args.out, "work_precision.csv"), rows)
    return rows


# ---------------------------------------------------------------- plots

COLOURS = {"verlet": "tab:blue", "gear": "tab:red"}


def stage_plot(args) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_csv(os.path.join(args.out, "work_precision.csv"))
    by = defaultdict(list)
    for r in rows:
        by[(r["measure"], r["integrator"])].append(r)

    panels = [
        ("Restitution coefficient  |e − e_ref|  (worst contact phase)",
         [("restitution_wall_disc", "-", "o", "disc on wall disc"), ("restitution_free_discs", "--", "s", "two free discs"),
          ("restitution_plate", ":", "^", "disc on plate")], "docs/MODEL.md §5: 3e-3 at dt 1e-3", 3e-3),
        ("Contact time  |t_c − t_ref| / t_ref  (worst phase)",
         [("contact_time_wall_disc", "-", "o", "disc on wall disc"), ("contact_time_free_discs", "--", "s", "two free discs")],
         None, None),
        ("Trajectory  RMS |Δr|  vs dt/8 reference (settled bed from t=0)",
         [("trajectory_rms_0.25T", ":", "v", "after T/4"), ("trajectory_rms_1T", "-", "o", "after 1 T"),
          ("trajectory_rms_2T", "--", "s", "after 2 T (chaos)")], None, None),
        ("Energy-budget residual  |ΔB| / turnover",
         [("energy_residual_2T", "-", "o", "2 periods (bench)"), (f"energy_residual_{OBS_PERIODS}T", "--", "s",
                                                                 f"{OBS_PERIODS} periods (CLI, replica mean)")],
         "the case fails at 0.5", None),
        (f"Δz: |mean(dt) − mean(ref)|, {OBS_REPLICAS} replicas × {OBS_PERIODS} T; below the dashed line = noise",
         [("delta_z_diff", "-", "o", "")], None, None),
        ("I: relative |mean(dt) − mean(ref)|; below the dashed line = noise",
         [("I_reldiff", "-", "o", "")], None, None),
    ]
    fig, axes = plt.subplots(3, 2, figsize=(13, 14.5))
    for ax, (title, series, note, hline) in zip(axes.flat, panels):
        for measure, ls, marker, label in series:
            for integ in ("verlet", "gear"):
                pts = by.get((measure, integ), [])
                pts = [p for p in pts if math.isfinite(fnum(p["error"])) and fnum(p["error"]) > 0]
                failed = [p for p in pts if "FAILED" in p.get("note", "")]
                for p in failed:  # a blown-up run: its "error" is not an error of the method
                    ax.plot(fnum(p["cpu_s_per_period"]), fnum(p["error"]), marker="x", ms=9, mew=2,
                            color=COLOURS[integ], ls="none")
                    ax.annotate(f"{integ} dt {fnum(p['dt']):.3g}: blew up", (fnum(p["cpu_s_per_period"]),
                                fnum(p["error"])), textcoords="offset points", xytext=(6, -3), fontsize=7,
                                color=COLOURS[integ])
                pts = [p for p in pts if p not in failed]
                if not pts:
                    continue
                pts.sort(key=lambda p: fnum(p["cpu_s_per_period"]))
                x = [fnum(p["cpu_s_per_period"]) for p in pts]
                y = [fnum(p["error"]) for p in pts]
                lab = f"{integ}" + (f", {label}" if label else "")
                ax.plot(x, y, ls=ls, marker=marker, color=COLOURS[integ], label=lab, ms=5, lw=1.4)
                ci = [fnum(p["error_ci95"]) for p in pts]
                if any(math.isfinite(c) for c in ci):
                    ax.plot(x, ci, ls="--", color=COLOURS[integ], lw=1.2, alpha=0.8,
                            label=f"{integ}: 95% CI of the difference (statistical noise)")
                if measure in ("restitution_wall_disc", "trajectory_rms_1T", "energy_residual_2T", "delta_z_diff") \
                        and integ == "verlet":
                    for p, xx, yy in zip(pts, x, y):
                        ax.annotate(f"{fnum(p['dt']):.2g}", (xx, yy), textcoords="offset points", xytext=(4, 5),
                                    fontsize=7, color="0.3")
        # Failed (unstable) points: marked at the top of the panel.
        for measure, _, _, _ in series:
            for integ in ("verlet", "gear"):
                for p in by.get((measure, integ), []):
                    if "FAILED" in p.get("note", "") and not math.isfinite(fnum(p["error"])):
                        ax.axvline(fnum(p["cpu_s_per_period"]), color=COLOURS[integ], ls=":", lw=1)
                        ax.text(fnum(p["cpu_s_per_period"]), 0.97, f" {integ} dt {fnum(p['dt']):.3g}: blew up",
                                transform=ax.get_xaxis_transform(), fontsize=7, color=COLOURS[integ],
                                rotation=90, va="top")
        if hline:
            ax.axhline(hline, color="0.5", lw=0.8, ls="-.")
        if note:
            ax.text(0.02, 0.03, note, transform=ax.transAxes, fontsize=8, color="0.35")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("CPU s per vibration period, paper case (200 grains)  [labels: dt]", fontsize=8)
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle("vibrobed work-precision: error vs cost, velocity Verlet (blue) and 5-value Gear (red)\n"
                 "x: CPU seconds per period of the paper case at that dt (this machine, no energy accounting)",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.965))
    save_png(fig, args.out, "work_precision.png")

    # Observables with CIs vs dt.
    obs_path = os.path.join(args.out, "observables.csv")
    if os.path.exists(obs_path):
        obs = read_csv(obs_path)
        fig, axes = plt.subplots(1, 3, figsize=(14, 4.3))
        for k, (key, ci, label) in enumerate((("delta_z_mean", "delta_z_ci95", "Δz (mean over replicas)"),
                                             ("I_mean", "I_ci95", "I over the window"),
                                             ("energy_residual_mean", None, "energy residual (20 periods)"))):
            ax = axes[k]
            for j, integ in enumerate(("verlet", "gear")):
                pts = sorted((r for r in obs if r["integrator"] == integ), key=lambda r: fnum(r["dt"]))
                x = np.array([fnum(r["dt"]) for r in pts]) * (1.0 + 0.06 * (j - 0.5))
                y = [fnum(r[key]) for r in pts]
                e = [fnum(r[ci]) for r in pts] if ci else None
                ax.errorbar(x, y, yerr=e, marker="o", capsize=3, color=COLOURS[integ], label=integ, lw=1.2)
            ax.set_xscale("log")
            if key.startswith("energy"):
                ax.set_yscale("log")
            ax.set_xlabel("dt")
            ax.set_title(label + ("  ±95% CI" if ci else ""), fontsize=10)
            ax.grid(True, which="both", alpha=0.25)
            ax.legend(fontsize=8)
        n = obs[0]["replicas"]
        fig.suptitle(f"Γ 5, ω 3, Dc 30: {n} replicas × {OBS_PERIODS} periods per point", fontsize=11)
        fig.tight_layout()
        save_png(fig, args.out, "observables.png")

    skin_path = os.path.join(args.out, "skin.csv")
    if os.path.exists(skin_path):
        sk = read_csv(skin_path)
        fig, ax = plt.subplots(figsize=(6.5, 4.3))
        x = [fnum(r["skin"]) for r in sk]
        ax.plot(x, [fnum(r["cpu_s_per_period"]) for r in sk], "o-", color="tab:blue", label="CPU s per period")
        ax.set_xlabel("neighbour.skin")
        ax.set_ylabel("CPU s per period (paper case)", color="tab:blue")
        ax2 = ax.twinx()
        ax2.plot(x, [fnum(r["steps_per_build"]) for r in sk], "s--", color="tab:green", label="steps per list build")
        ax2.set_yscale("log")
        ax2.set_ylabel("steps per mobile-list build", color="tab:green")
        ax.set_title("Cost and list rebuilds vs skin (G5 ω3 Dc30, dt 1e-3)", fontsize=10)
        ax.grid(True, alpha=0.25)
        fig.tight_layout()
        save_png(fig, args.out, "skin.png")

    rep_path = os.path.join(args.out, "replicas.csv")
    if os.path.exists(rep_path):
        rp = read_csv(rep_path)
        fig, ax = plt.subplots(figsize=(6.5, 4.3))
        n = np.array([fnum(r["n"]) for r in rp])
        m = np.array([fnum(r["sem_mean"]) for r in rp])
        lo = np.array([fnum(r["sem_p10"]) for r in rp])
        hi = np.array([fnum(r["sem_p90"]) for r in rp])
        ax.errorbar(n, m, yerr=[m - lo, hi - m], fmt="o", capsize=4, label="measured sem (mean, 10-90% of subsets)")
        nn = np.linspace(2, n.max(), 50)
        ax.plot(nn, fnum(rp[0]["sd_all"]) / np.sqrt(nn), "k--", lw=1, label=f"sd/√n, sd = {fnum(rp[0]['sd_all']):.2f}")
        for r in rp:
            ax.annotate(f"{fnum(r['cost_s']):.0f} s", (fnum(r["n"]), fnum(r["sem_mean"])), textcoords="offset points",
                        xytext=(6, 4), fontsize=8)
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("replicas n  [labels: wall s of n cases, 2 workers, shared machine]")
        ax.set_ylabel("sem of Δz across replicas")
        ax.set_title(f"sem of Δz vs replicas (G5 ω3 Dc30, {REPLICA_PERIODS} periods)", fontsize=10)
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=8)
        fig.tight_layout()
        save_png(fig, args.out, "replicas.png")
