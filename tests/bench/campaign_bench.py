#!/usr/bin/python3
"""Campaign-runner benchmarks, measured side by side in one run with real mpirun:

  1. scheduler overhead per case: the master's CPU time handling a case
     (runs/scheduler_busy_s / cases) and the whole per-case overhead
     (workers x wall - sum of case wall times) / cases, on 240 tiny cases;
  2. archive writing as a fraction of the quick campaign's wall time;
  3. parallel efficiency of the quick campaign on the machine's cores:
     T(1 rank) / (cores x T(cores + 1 ranks)), repeated --repeat times (median).

Usage: tests/bench/campaign_bench.py [--vibrobed build/src/app/vibrobed] [--repeat 1] [--skip-efficiency]
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tests/bench/ -> the repository

TINY = """[campaign]
name = "tiny"
scene = "{root}/campaigns/scenes/maeno1995_notube.toml"
replicas = 12
seed = 1
output = "tiny.h5"
[set]
"grains.count" = 1
"run.periods" = 1.0
"run.transient_periods" = 0
"init.drag_time" = 0.0
"init.free_settle_time" = 0.0
[axes]
"drive.gamma" = [1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 5.5, 6.0, 6.5, 7.0, 7.5, 8.0, 8.5, 9.0, 9.5, 10.0, 10.5]
"""


def sweep(vibrobed, campaign, out, ranks):
    start = time.perf_counter()
    cmd = ["mpirun", "-n", str(ranks), vibrobed, "sweep", campaign, "--out", out, "--progress-interval", "1000"]
    subprocess.run(cmd, check=True, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--vibrobed", default=os.path.join(ROOT, "build/src/app/vibrobed"))
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--skip-efficiency", action="store_true")
    args = ap.parse_args()
    cores = os.cpu_count()
    work = tempfile.mkdtemp(prefix="vibrobed-bench-")

    tiny = os.path.join(work, "tiny.toml")
    with open(tiny, "w") as f:
        f.write(TINY.format(root=ROOT))
    wall = sweep(args.vibrobed, tiny, os.path.join(work, "tiny.h5"), cores + 1)
    with h5py.File(os.path.join(work, "tiny.h5"), "r") as f:
        n = len(f["cases/status"])
        busy = f["runs/scheduler_busy_s"][0]
        case_wall = np.nansum(f["cases/wall_s"][:])
        write = f["attempts/write_s"][:]
        write_s = np.nansum(write[np.isfinite(write)])
        setup, finalise = f["runs/setup_s"][0], f["runs/finalise_s"][0]
    print(f"scheduler: {n} tiny cases on {cores} workers in {wall:.2f} s")
    print(f"  master CPU handling a case:        {1e6 * busy / n:8.1f} us per case")
    print(f"  all per-case overhead (incl. I/O): {1e3 * (cores * (wall - setup - finalise) - case_wall) / n:8.3f} ms per case"
          f" (includes mpirun start-up spread over the cases)")
    print(f"  archive writes per case:           {1e3 * write_s / n:8.3f} ms")

    quick = os.path.join(ROOT, "campaigns/quick.toml")
    t_parallel = []
    t_serial = []
    for r in range(args.repeat):
        out = os.path.join(work, f"quick-p{r}.h5")
        t_parallel.append(sweep(args.vibrobed, quick, out, cores + 1))
        if not args.skip_efficiency:
            t_serial.append(sweep(args.vibrobed, quick, os.path.join(work, f"quick-s{r}.h5"), 1))
    with h5py.File(os.path.join(work, "quick-p0.h5"), "r") as f:
        write = f["attempts/write_s"][:]
        write_s = np.nansum(write[np.isfinite(write)])
        setup, finalise = f["runs/setup_s"][0], f["runs/finalise_s"][0]
        wall = t_parallel[0]
    archive_s = setup + finalise + write_s / cores
    print(f"archive: quick campaign {wall:.1f} s; create {setup:.3f} s, finalise {finalise:.3f} s, "
          f"case writes {write_s:.3f} s over {cores} workers")
    print(f"  archive share of the campaign: {100 * archive_s / wall:.3f} %  (target < 1 %)")
    if t_serial:
        eff = [s / (cores * p) for s, p in zip(t_serial, t_parallel)]
        print(f"parallel efficiency, quick campaign, {cores} cores: median {100 * statistics.median(eff):.1f} % "
              f"(T1 = {statistics.median(t_serial):.1f} s, T{cores}+1 ranks = {statistics.median(t_parallel):.1f} s, "
              f"{args.repeat} pair(s); target >= 90 %)")


if __name__ == "__main__":
    sys.exit(main())
