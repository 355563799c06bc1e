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
import itertools
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import threading

import numpy as np

from . import accuracy_report as report
from .accuracy_report import (OBS_DTS, OBS_PERIODS, OBS_REPLICAS, OBS_TRANSIENT, REPLICA_COUNT, REPLICA_PERIODS,
                              REPLICA_TRANSIENT, log,
                              stage_plot, stage_table, write_csv)

ROOT = os.getcwd()  # the source tree (--root); main() sets it

STAGES = ("bounds", "contacts", "trajectory", "skin", "observables", "replicas", "table", "plot")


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
    ROOT = report.ROOT = os.path.abspath(args.root)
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
