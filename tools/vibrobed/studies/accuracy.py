"""Work-precision study: what accuracy costs in time (docs/ACCURACY.md).

Drives build/tests/bench/accuracy (single contacts, trajectory divergence, energy
budget residual, neighbour skin) and the CLI `vibrobed run SCENE --set k=v
--json` (delta z and I over seed replicas as functions of dt), runs a small
campaign for the replica count study (`mpirun vibrobed sweep`), and writes

    docs/accuracy/stability_bounds.csv  linear stability bound omega dt of Verlet and Gear (amplification matrix)
    docs/accuracy/contacts.csv      bench: restitution and contact time, per target, integrator, dt
    docs/accuracy/trajectory.csv    bench: position error vs a dt/8 reference at several horizons
    docs/accuracy/skin.csv          bench: cost and list builds vs neighbour skin
    docs/accuracy/observables_runs.csv   CLI: one row per run (seed, dt, integrator)
    docs/accuracy/observables.csv   ensemble mean and 95% CI of delta z, I, energy residual per dt
    docs/accuracy/replicas.csv      sem of delta z for n replicas, from the campaign archive
    docs/accuracy/work_precision.csv  the combined table: error and cost per measure, integrator, dt
    docs/accuracy/work_precision.png  error vs CPU seconds per period, log-log
    docs/accuracy/observables.png, skin.png, replicas.png

Stages run in order and can be picked with --stages; every stage writes its
CSV, so `--stages table,plot` only redraws from the stored CSVs.

    python3 -m vibrobed.studies.accuracy --build build-acc      # everything (~15 min CPU)
    python3 -m vibrobed.studies.accuracy --stages table,plot    # redraw only

Run from the root of the source tree (or give --root): it reads the shipped
scene and writes docs/accuracy/ there.

Costs are CPU seconds (the machine is shared; CPU time is the steadier
measure), of the paper case (200 grains, 1000 sub-particles) per vibration
period, without energy accounting, on this machine.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import threading
from collections import defaultdict

import numpy as np

ROOT = os.getcwd()  # the source tree (--root); main() sets it

STAGES = ("bounds", "contacts", "trajectory", "skin", "observables", "replicas", "table", "plot")

# Observables: Gamma 5, omega 3, Dc 30 (the scene's defaults), 20 periods (5 transient), seeds 1..N.
OBS_DTS = (0.008, 0.004, 0.002, 0.001, 0.00025)
OBS_PERIODS = 20
OBS_TRANSIENT = 5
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


def run_timed(cmd: list[str], cwd: str | None = None) -> tuple[str, str, int, float]:
    """Runs cmd; returns stdout, stderr, exit code and the child's CPU seconds (user + sys)."""
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=cwd, text=True)
    out_chunks, err_chunks = [], []
    t_out = threading.Thread(target=lambda: out_chunks.append(p.stdout.read()))
    t_err = threading.Thread(target=lambda: err_chunks.append(p.stderr.read()))
    t_out.start()
    t_err.start()
    _, status, usage = os.wait4(p.pid, 0)
    t_out.join()
    t_err.join()
    p.returncode = os.waitstatus_to_exitcode(status)
    return "".join(out_chunks), "".join(err_chunks), p.returncode, usage.ru_utime + usage.ru_stime


# ---------------------------------------------------------------- linear stability bounds

GEAR_CORRECTOR = (19 / 120, 3 / 4, 1.0, 1 / 2, 1 / 12)  # src/core/integrate.cpp GearCorrect


def amplification(integrator: str, h: float) -> np.ndarray:
    """One step on x'' = -w^2 x with h = w dt, as a matrix on the scaled state."""
    if integrator == "verlet":  # kick-drift-kick on (x, dt v)
        m = np.zeros((2, 2))
        for col, (x, v) in enumerate(((1.0, 0.0), (0.0, 1.0))):
            x1 = x + v - 0.5 * h * h * x
            v1 = v - 0.5 * h * h * (x + x1)
            m[:, col] = (x1, v1)
        return m
    # Gear: r = (x, dt v, dt^2/2 a, dt^3/6 b, dt^4/24 c); Pascal predictor, then the
    # corrector with the error e = dt^2/2 f(x_p) - r2_p = -h^2/2 x_p - r2_p.
    pascal = np.array([[1, 1, 1, 1, 1], [0, 1, 2, 3, 4], [0, 0, 1, 3, 6], [0, 0, 0, 1, 4], [0, 0, 0, 0, 1]], float)
    e = np.zeros(5)
    e[0], e[2] = -0.5 * h * h, -1.0
    return (np.eye(5) + np.outer(GEAR_CORRECTOR, e)) @ pascal


def spectral_radius(integrator: str, h: float) -> float:
    return float(max(abs(np.linalg.eigvals(amplification(integrator, h)))))


def stage_bounds(args) -> None:
    rows = []
    for integrator in ("verlet", "gear"):
        lo, hi = 0.05, 3.0  # the h where the spectral radius jumps above 1 (a few 1e-3 for Gear below it)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if spectral_radius(integrator, mid) > 1.01:
                hi = mid
            else:
                lo = mid
        rows.append({"integrator": integrator, "stability_bound_omega_dt": f"{lo:.4f}",
                     "rho_at_0.3": f"{spectral_radius(integrator, 0.3):.8f}",
                     "rho_at_0.9": f"{spectral_radius(integrator, 0.9):.8f}",
                     "rho_at_bound_plus_0.05": f"{spectral_radius(integrator, lo + 0.05):.4f}"})
        log(f"bounds: {integrator}: stable for omega dt < {lo:.4f}")
    write_csv(os.path.join(args.out, "stability_bounds.csv"), rows)


# ---------------------------------------------------------------- bench stages

def stage_bench(args, mode: str, extra: list[str]) -> None:
    exe = os.path.join(args.build, "tests", "bench", "accuracy")
    if not os.access(exe, os.X_OK):
        sys.exit(f"accuracy: {exe} not found: build the 'accuracy' target first")
    log(f"{mode}: {exe} {mode} {' '.join(extra)}")
    out, err, code, cpu = run_timed([exe, mode] + extra)
    if code != 0:
        sys.exit(f"accuracy: {mode} failed ({code}):\n{err}")
    path = os.path.join(args.out, f"{mode}.csv")
    with open(path, "w") as f:
        f.write(out)
    log(f"{mode}: {cpu:.1f} CPU s, wrote {os.path.relpath(path, ROOT)}")


# ---------------------------------------------------------------- observables via the CLI

def cli_run(args, sets: dict) -> dict:
    cmd = [args.cli, "run", os.path.join(ROOT, "campaigns", "scenes", "maeno1995.toml"), "--json"]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={v}"]
    out, err, code, cpu = run_timed(cmd)
    try:
        d = json.loads(out.strip().splitlines()[-1])
    except (json.JSONDecodeError, IndexError):
        d = {"status": "error", "reason": err.strip()[-300:]}
    d["cpu_s"] = cpu
    d["exit_code"] = code
    return d


def stage_observables(args) -> None:
    jobs = []
    for integrator in ("verlet", "gear"):
        for dt in OBS_DTS:
            for seed in range(1, args.replicas + 1):
                jobs.append((integrator, dt, seed))
    # The most expensive first, so the two workers finish together.
    jobs.sort(key=lambda j: -1.0 / j[1])
    rows: list[dict] = []
    lock = threading.Lock()
    pending = list(jobs)

    def worker():
        while True:
            with lock:
                if not pending:
                    return
                integrator, dt, seed = pending.pop(0)
            sets = {"run.dt": dt, "run.integrator": integrator, "run.seed": seed, "run.periods": OBS_PERIODS,
                    "run.transient_periods": OBS_TRANSIENT,
                    "scene.measurements": '["delta_z","flow","monitors","energy"]'}
            d = cli_run(args, sets)
            row = {"integrator": integrator, "dt_target": dt, "dt": d.get("dt"), "seed": seed,
                   "periods": OBS_PERIODS, "status": d.get("status"), "reason": d.get("reason", ""),
                   "delta_z_mean": d.get("delta_z_mean"), "delta_z_sem": d.get("delta_z_sem"),
                   "I": d.get("I"), "I_per_period": d.get("I_per_period"),
                   "energy_residual": (d.get("monitors") or {}).get("energy_residual"),
                   "max_spring_strain": (d.get("monitors") or {}).get("max_spring_strain"),
                   "max_grains_outside": (d.get("monitors") or {}).get("max_grains_outside"),
                   "steps": d.get("steps"), "settle_steps": d.get("settle_steps"),
                   "wall_s": d.get("wall_s"), "timed_wall_s": d.get("timed_wall_s"), "cpu_s": d["cpu_s"]}
            with lock:
                rows.append(row)
                log(f"observables: {integrator} dt {dt:g} seed {seed}: {row['status']} dz {row['delta_z_mean']} "
                    f"I {row['I']} ({d['cpu_s']:.1f} CPU s; {len(rows)}/{len(jobs)})")

    threads = [threading.Thread(target=worker) for _ in range(max(1, args.jobs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    rows.sort(key=lambda r: (r["integrator"], -r["dt_target"], r["seed"]))
    write_csv(os.path.join(args.out, "observables_runs.csv"), rows)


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

def stage_replicas(args) -> None:
    from .. import archive as va

    archive = args.archive
    if not archive:
        tmp = tempfile.mkdtemp(prefix="vibrobed-acc-")
        camp = os.path.join(tmp, "replicas.toml")
        archive = os.path.join(tmp, "replicas.h5")
        scene = os.path.join(ROOT, "campaigns", "scenes", "maeno1995.toml")
        with open(camp, "w") as f:
            f.write(f'[campaign]\nname = "replicas"\nscene = "{scene}"\nreplicas = {args.replica_count}\n'
                    f'seed = 20260401\noutput = "{archive}"\n\n[set]\n"run.periods" = {REPLICA_PERIODS}.0\n'
                    f'"run.transient_periods" = {REPLICA_TRANSIENT}\n')
        env = dict(os.environ)
        env.update({"OMPI_MCA_rmaps_base_oversubscribe": "1", "OMPI_MCA_btl": "self,vader,tcp",
                    "OMPI_MCA_btl_tcp_if_include": "lo", "OMPI_MCA_oob_tcp_if_include": "lo", "OMPI_MCA_pml": "ob1"})
        if os.getuid() == 0:
            env.update({"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"})
        cmd = ["mpirun", "-n", str(args.jobs + 1), args.cli, "sweep", camp, "--out", archive,
               "--progress-interval", "30"]
        log("replicas: " + " ".join(cmd))
        p = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"accuracy: sweep failed ({p.returncode}):\n{p.stderr[-2000:]}")
    log(f"replicas: reading {archive}")
    with va.open_archive(archive) as a:
        dz = np.asarray(a.case("delta_z_mean"), float)
        sem_in = np.asarray(a.case("delta_z_sem"), float)
        wall = np.asarray(a.case("wall_s"), float)
        seeds = np.asarray(a.case("seed"))
        status = np.asarray(a.status)
        ok = a.has_status("done")
        names = [a.status_name(code) for code in status]
    rows = [{"case": i, "seed": int(seeds[i]), "status": names[i],
             "delta_z_mean": dz[i], "delta_z_sem_within": sem_in[i], "wall_s": wall[i]} for i in range(len(dz))]
    write_csv(os.path.join(args.out, "replica_cases.csv"), rows)
    dz, sem_in, wall = dz[ok], sem_in[ok], wall[ok]
    n_all = len(dz)
    sd_all = float(np.std(dz, ddof=1))
    rng = random.Random(7)
    out = []
    for n in (2, 4, 8, 16):
        if n > n_all:
            continue
        combos = list(itertools.combinations(range(n_all), n)) if math.comb(n_all, n) <= 4000 else \
            [tuple(rng.sample(range(n_all), n)) for _ in range(4000)]
        sems = np.array([np.std(dz[list(c)], ddof=1) / math.sqrt(n) for c in combos])
        disjoint = [np.std(dz[k * n:(k + 1) * n], ddof=1) / math.sqrt(n) for k in range(n_all // n)]
        out.append({"n": n, "subsets": len(combos), "sem_mean": float(sems.mean()),
                    "sem_p10": float(np.percentile(sems, 10)), "sem_p90": float(np.percentile(sems, 90)),
                    "sem_disjoint": " ".join(f"{s:.3f}" for s in disjoint),
                    "sem_expected": sd_all / math.sqrt(n), "sd_all": sd_all, "n_all": n_all,
                    "mean_within_run_sem": float(np.nanmean(sem_in)),
                    "cost_s": n * float(np.mean(wall)), "case_wall_s": float(np.mean(wall)),
                    "delta_z_all_mean": float(np.mean(dz))})
    write_csv(os.path.join(args.out, "replicas.csv"), out)


# ---------------------------------------------------------------- combined table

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


def main(argv=None) -> None:
    global ROOT
    ap = argparse.ArgumentParser(prog="python3 -m vibrobed.studies.accuracy", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", default=os.getcwd(), help="the vibrobed source tree (default: the current directory)")
    ap.add_argument("--build", default=None, help="build directory (default ROOT/build)")
    ap.add_argument("--cli", help="vibrobed executable (default BUILD/src/app/vibrobed)")
    ap.add_argument("--out", default=None, help="output directory (default ROOT/docs/accuracy)")
    ap.add_argument("--stages", default=",".join(STAGES), help="comma separated, from " + ",".join(STAGES))
    ap.add_argument("--jobs", type=int, default=2, help="concurrent CLI runs / campaign workers (default 2)")
    ap.add_argument("--replicas", type=int, default=OBS_REPLICAS, help="seeds per dt for the observables")
    ap.add_argument("--replica-count", type=int, default=REPLICA_COUNT, help="campaign replicas for the sem study")
    ap.add_argument("--archive", help="replicas stage: read this campaign archive instead of running one")
    args = ap.parse_args(argv)
    ROOT = os.path.abspath(args.root)
    if not os.path.isfile(os.path.join(ROOT, "campaigns", "scenes", "maeno1995.toml")):
        sys.exit(f"accuracy: '{ROOT}' is not the vibrobed source tree (no campaigns/scenes/maeno1995.toml): "
                 "run from its root or give --root")
    args.build = os.path.abspath(args.build or os.path.join(ROOT, "build"))
    args.out = args.out or os.path.join(ROOT, "docs", "accuracy")
    args.cli = args.cli or os.path.join(args.build, "src", "app", "vibrobed")
    os.makedirs(args.out, exist_ok=True)
    stages = [s for s in args.stages.split(",") if s]
    for s in stages:
        if s not in STAGES:
            sys.exit(f"accuracy: unknown stage {s}")
    if "bounds" in stages:
        stage_bounds(args)
    if "contacts" in stages:
        stage_bench(args, "contacts", [])
    if "trajectory" in stages:
        stage_bench(args, "trajectory", ["--periods", "2"])
    if "skin" in stages:
        stage_bench(args, "skin", ["--periods", "5", "--warm", "5", "--check-steps", "2094"])
    if "observables" in stages:
        stage_observables(args)
    if "replicas" in stages:
        stage_replicas(args)
    if "table" in stages:
        stage_table(args)
    if "plot" in stages:
        stage_plot(args)


if __name__ == "__main__":
    main()
