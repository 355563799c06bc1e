#!/usr/bin/python3
"""Peer benchmark: the disc scene in vibrobed and in LAMMPS, side by side.

Runs the same scene (campaigns/scenes/discs.toml, scenes::Discs(N); mapping in
tests/bench/LAMMPS.md, LAMMPS input tests/bench/lammps/discs.in) for N = 1000, 4000, 16000
discs, vibrobed and LAMMPS alternating, one core each (taskset), REPS runs of
each. Both settle 10 vibration periods from the 40-row lattice and then time 5
periods (5235 steps). Prints atom-steps per second over the timed steps only,
by wall clock and by CPU time (the CPU rate is the one to trust on a loaded
machine), and the median ratio vibrobed / LAMMPS.

  tests/bench/peer_bench.py --build build-perf                  # Google Benchmark BM_Discs, skin 1.0 and 3.0
  tests/bench/peer_bench.py --build build-perf --n 1000 --reps 3
  tests/bench/peer_bench.py --vibrobed-cli build-full/src/app/vibrobed   # `vibrobed run --json` (wall clock only)

vibrobed side: tests/bench/core_bench BM_Discs/n:N/skin10:S (settles 10 periods
untimed, times 5; real and CPU time from its JSON), or with --vibrobed-cli the
CLI on campaigns/scenes/discs.toml (10 transient periods, 20 timed; its
sub_particle_steps_per_s is wall clock over the timed phase).
LAMMPS side: the second `run` of discs.in; "Loop time of T ... for S steps with
M atoms" and "X% CPU use" give S M / T (wall) and S M / (T X / 100) (CPU).
"""

import argparse
import json
import math
import os
import random
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tests/bench/ -> the repository
ROWS = 40          # lattice rows (init.lattice_rows)
SPACING = 8.6      # init.lattice_spacing
Z0 = 6.0           # init.lattice_z0
STEPS_PER_PERIOD = 1047  # round(T / 0.002), T = 2 pi / 3
SETTLE_PERIODS = 10
TIMED_PERIODS = 5


def width(n):
    return 180.0 * n / 1000.0


def write_lattice(path, n, seed=1):
    """The vibrobed lattice of a disc scene (PlaceGrainsOnLattice with lattice_rows):
    cols = ceil(N / 40), x = (k % cols + 0.5) W / cols, z = 6 + (k // cols) 8.6, and
    small random velocities |v| < 0.15 (not vibrobed's random stream: irrelevant
    after 10 periods of shaking)."""
    w = width(n)
    cols = (n + ROWS - 1) // ROWS
    sx = w / cols
    rng = random.Random(seed)
    with open(path, "w") as f:
        f.write("vibrobed disc scene: %d discs on a %d-row lattice\n\n" % (n, ROWS))
        f.write("%d atoms\n1 atom types\n\n" % n)
        f.write("-3.0 %.6f xlo xhi\n-20.0 600.0 ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n" % (w + 3.0))
        for k in range(n):
            f.write("%d 1 6.0 1.0 %.12f %.12f 0.0\n" % (k + 1, (k % cols + 0.5) * sx, Z0 + (k // cols) * SPACING))
        f.write("\nVelocities\n\n")
        for k in range(n):
            s, d = 0.15 * rng.random(), 2 * math.pi * rng.random()
            f.write("%d %.12f %.12f 0.0 0.0 0.0 0.0\n" % (k + 1, s * math.cos(d), s * math.sin(d)))


def pinned(cpu, cmd):
    return (["taskset", "-c", str(cpu)] if cpu is not None and shutil.which("taskset") else []) + cmd


def run_lammps(lmp, workdir, n, cpu):
    data = os.path.join(workdir, "discs_%d.data" % n)
    if not os.path.exists(data):
        write_lattice(data, n)
    cmd = pinned(cpu, [lmp, "-in", os.path.join(ROOT, "tests", "bench", "lammps", "discs.in"), "-log", "none",
                       "-var", "data", data, "-var", "width", "%.6f" % width(n),
                       "-var", "settle", str(SETTLE_PERIODS * STEPS_PER_PERIOD),
                       "-var", "timed", str(TIMED_PERIODS * STEPS_PER_PERIOD)])
    env = dict(os.environ, OMP_NUM_THREADS="1")
    out = subprocess.run(cmd, cwd=workdir, env=env, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError("LAMMPS failed:\n" + out.stdout[-3000:] + out.stderr[-3000:])
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on 1 procs for (\d+) steps with (\d+) atoms\s*\n"
                       r"(?:.*\n)*?\s*([0-9.]+)% CPU use", out.stdout)
    if len(loops) < 2:
        raise RuntimeError("no timed run in the LAMMPS output:\n" + out.stdout[-3000:])
    t, steps, atoms, cpu_pct = loops[-1]
    t, steps, atoms, cpu_pct = float(t), int(steps), int(atoms), float(cpu_pct)
    spins = re.findall(r"^\s+\d+\s+\d+\s+\S+\s+(\S+)\s+(\S+)\s*$", out.stdout, re.M)
    max_spin = max((max(abs(float(a)), abs(float(b))) for a, b in spins), default=float("nan"))
    version = re.search(r"^LAMMPS \((.*)\)", out.stdout, re.M)
    return {
        "wall_rate": steps * atoms / t,
        "cpu_rate": steps * atoms / (t * cpu_pct / 100.0),
        "atoms": atoms,
        "steps": steps,
        "max_spin": max_spin,
        "version": version.group(1) if version else "?",
    }


def run_core_bench(binary, n, skin10, cpu):
    flt = "^BM_Discs/n:%d/skin10:%d/" % (n, skin10)
    cmd = pinned(cpu, [binary, "--benchmark_filter=" + flt, "--benchmark_format=json"])
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError("core_bench failed:\n" + out.stderr[-3000:])
    doc = json.loads(out.stdout)
    runs = [b for b in doc["benchmarks"] if b.get("run_type", "iteration") == "iteration"]
    if not runs:
        raise RuntimeError("no benchmark matched " + flt)
    b = runs[0]
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b["time_unit"]]
    atom_steps = n * b["steps"]
    return {
        "wall_rate": atom_steps / (b["real_time"] * scale),
        "cpu_rate": atom_steps / (b["cpu_time"] * scale),
        "rss_MiB": b.get("max_rss_MiB", float("nan")),
    }


def run_cli(binary, n, cpu):
    cmd = pinned(cpu, [binary, "run", os.path.join(ROOT, "campaigns", "scenes", "discs.toml"),
                       "--set", "grains.count=%d" % n, "--set", "vessel.width=%g" % width(n), "--json"])
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if out.returncode != 0:
        raise RuntimeError("vibrobed run failed:\n" + out.stderr[-3000:])
    line = [l for l in out.stdout.splitlines() if l.startswith("{")][-1]
    rate = json.loads(line)["sub_particle_steps_per_s"]
    return {"wall_rate": rate, "cpu_rate": float("nan")}


def loadavg():
    try:
        return " ".join(open("/proc/loadavg").read().split()[:3])
    except OSError:
        return "?"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build-perf", help="vibrobed build directory with tests/bench/core_bench")
    ap.add_argument("--vibrobed-cli", help="use `vibrobed run ... --json` (this binary) instead of core_bench")
    ap.add_argument("--lmp", default=shutil.which("lmp") or "lmp", help="LAMMPS binary")
    ap.add_argument("--n", type=int, nargs="+", default=[1000, 4000, 16000])
    ap.add_argument("--skin", type=float, nargs="+", default=[1.0, 3.0],
                    help="vibrobed neighbour skins to run (core_bench registers 1.0 and 3.0)")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--cpus", default="1,1", help="cores for vibrobed,LAMMPS (taskset); runs alternate")
    ap.add_argument("--workdir", help="where the LAMMPS data files go (default: a temporary directory)")
    ap.add_argument("--json", help="write every run and the summary here")
    args = ap.parse_args()

    vib_cpu, lmp_cpu = (int(c) for c in args.cpus.split(","))
    core_bench = os.path.join(args.build, "tests", "bench", "core_bench")
    if not args.vibrobed_cli and not os.path.exists(core_bench):
        sys.exit("no %s: build it (cmake --build %s --target core_bench)" % (core_bench, args.build))
    variants = ["cli"] if args.vibrobed_cli else ["skin %.1f" % s for s in args.skin]
    workdir = args.workdir or tempfile.mkdtemp(prefix="peer_bench_")
    os.makedirs(workdir, exist_ok=True)

    print("load average before: %s (%d cores)" % (loadavg(), os.cpu_count()))
    print("vibrobed on core %d, LAMMPS on core %d, alternating, %d runs each; %d settling + %d timed periods"
          % (vib_cpu, lmp_cpu, args.reps, SETTLE_PERIODS, TIMED_PERIODS))
    record = {"runs": [], "summary": []}
    for n in args.n:
        lmp_runs, vib_runs = [], {v: [] for v in variants}
        for r in range(args.reps):
            for v in variants:
                if v == "cli":
                    res = run_cli(args.vibrobed_cli, n, vib_cpu)
                else:
                    res = run_core_bench(core_bench, n, int(round(10 * float(v.split()[1]))), vib_cpu)
                vib_runs[v].append(res)
                record["runs"].append(dict(code="vibrobed", variant=v, n=n, rep=r, **res))
            res = run_lammps(args.lmp, workdir, n, lmp_cpu)
            lmp_runs.append(res)
            record["runs"].append(dict(code="lammps", n=n, rep=r, **res))
            print("  N %5d run %d: LAMMPS %.2f M/s (cpu %.2f)  " % (n, r + 1, res["wall_rate"] / 1e6, res["cpu_rate"] / 1e6)
                  + "  ".join("vibrobed %s %.2f M/s (cpu %.2f)" % (v, vib_runs[v][-1]["wall_rate"] / 1e6,
                                                                     vib_runs[v][-1]["cpu_rate"] / 1e6) for v in variants),
                  flush=True)
        med = lambda runs, key: statistics.median(x[key] for x in runs)
        lw, lc = med(lmp_runs, "wall_rate"), med(lmp_runs, "cpu_rate")
        for v in variants:
            vw, vc = med(vib_runs[v], "wall_rate"), med(vib_runs[v], "cpu_rate")
            # Median of the run-by-run ratios (runs r of both codes were taken back to back).
            rw = statistics.median(a["wall_rate"] / b["wall_rate"] for a, b in zip(vib_runs[v], lmp_runs))
            rc = statistics.median(a["cpu_rate"] / b["cpu_rate"] for a, b in zip(vib_runs[v], lmp_runs))
            row = dict(n=n, variant=v, lammps_wall=lw, lammps_cpu=lc, vibrobed_wall=vw, vibrobed_cpu=vc,
                       ratio_wall=rw, ratio_cpu=rc, lammps_atoms=min(x["atoms"] for x in lmp_runs),
                       lammps_max_spin=max(x["max_spin"] for x in lmp_runs), lammps_version=lmp_runs[0]["version"])
            record["summary"].append(row)
    print("load average after: %s" % loadavg())
    print()
    print("atom-steps per second over the timed steps, medians of %d runs (M/s); ratio = median of vibrobed/LAMMPS per run pair"
          % args.reps)
    print("%6s %-9s | %8s %8s | %8s %8s | %7s %7s | %s" % ("N", "vibrobed", "LAMMPS", "(cpu)", "vibrobed", "(cpu)",
                                                          "ratio", "(cpu)", "LAMMPS atoms left, max |omega|"))
    for row in record["summary"]:
        print("%6d %-9s | %8.2f %8.2f | %8.2f %8.2f | %7.2f %7.2f | %d, %g" % (
            row["n"], row["variant"], row["lammps_wall"] / 1e6, row["lammps_cpu"] / 1e6, row["vibrobed_wall"] / 1e6,
            row["vibrobed_cpu"] / 1e6, row["ratio_wall"], row["ratio_cpu"], row["lammps_atoms"], row["lammps_max_spin"]))
    print("LAMMPS version: %s" % (record["summary"][0]["lammps_version"] if record["summary"] else "?"))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(record, f, indent=1)


if __name__ == "__main__":
    main()
