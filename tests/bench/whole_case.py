#!/usr/bin/python3
"""The whole paper case, process start to exit, in variants side by side.

Runs `vibrobed run SCENE --seed S --json -q` with each variant's `--set`
overrides alternately (the order rotates every repetition), pinned to one core,
REPS times each, and prints per variant the median CPU time (user + sys of the
child process, from wait4) and wall time, the settling and run steps, and the
ratio of each median to the first variant's. CPU time, because the machine is
shared (docs/PERFORMANCE.md). The default variants are the issue's case (40
periods at ω 3 after the paper's settling, no pre-shake) and the shipped scene
(140 periods after the 20-period pre-shake), each with the settling stages at
the run's dt and at 5 × it (init.settle_dt_factor, docs/PREPARATION.md).
With --before OLD, every variant also runs with the binary OLD, in the same
rotation, and each line gives OLD's median and the ratio new / old (a change
that must keep the bits also shows the same state hash on both):

  tests/bench/whole_case.py build/src/app/vibrobed --reps 3
  tests/bench/whole_case.py build/src/app/vibrobed --before /tmp/old/vibrobed --reps 5
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "campaigns" / "scenes" / "maeno1995.toml"
ISSUE_CASE = ["run.periods=40", "run.transient_periods=5", "init.preshake_periods=0"]
VARIANTS = {
    "40 periods, settle at dt": ISSUE_CASE,
    "40 periods, settle at 5 dt": ISSUE_CASE + ["init.settle_dt_factor=5"],
    "shipped scene, settle at dt": [],
    "shipped scene, settle at 5 dt": ["init.settle_dt_factor=5"],
}


def run_once(binary: str, sets: list[str], seed: int, core: int) -> dict:
    cmd = [binary, "run", str(SCENE), "--seed", str(seed), "--json", "-q"]
    for s in sets:
        cmd += ["--set", s]
    if shutil.which("taskset"):
        cmd = ["taskset", "-c", str(core)] + cmd
    start = time.perf_counter()
    child = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    out, err = child.communicate(timeout=3600)
    wall = time.perf_counter() - start
    if child.returncode != 0:
        sys.exit(f"whole_case: {' '.join(cmd)} failed ({child.returncode}): {err.strip()[-500:]}")
    # communicate() reaped the child; its rusage is in the children's totals.
    return {"wall": wall, "json": json.loads(out)}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("vibrobed", help="the vibrobed binary")
    p.add_argument("--reps", type=int, default=3, help="runs of each variant (default 3)")
    p.add_argument("--seed", type=int, default=1, help="case seed (default 1)")
    p.add_argument("--core", type=int, default=1, help="core to pin to (default 1)")
    p.add_argument("--only", action="append", help="variant names to run (default: all)")
    p.add_argument("--before", help="a second vibrobed binary to run beside the first, variant by variant")
    args = p.parse_args(argv)
    names = args.only or list(VARIANTS)
    binaries = {"new": args.vibrobed}
    if args.before:
        binaries["old"] = args.before
    runs = [(n, b) for n in names for b in binaries]
    cpu = {run: [] for run in runs}
    wall = {run: [] for run in runs}
    steps = {}
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    for r in range(args.reps):
        for k in range(len(runs)):
            name, which = runs[(k + r) % len(runs)]
            before = os.times()
            res = run_once(binaries[which], VARIANTS[name], args.seed, args.core)
            after = os.times()
            cpu[name, which].append((after.children_user - before.children_user) +
                                    (after.children_system - before.children_system))
            wall[name, which].append(res["wall"])
            j = res["json"]
            steps[name, which] = (j["settle_steps"], j["steps"], j["state_hash"])
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    ref = statistics.median(cpu[names[0], "new"])
    old_head = f" {'old CPU s':>9} {'new / old':>9}  old hash" if args.before else ""
    print(f"{'variant':32} {'settle steps':>12} {'run steps':>10} {'CPU s (median)':>15} {'range':>13} "
          f"{'wall s':>7} {'CPU / first':>11}  state hash{old_head}")
    for n in names:
        c = statistics.median(cpu[n, "new"])
        line = (f"{n:32} {steps[n, 'new'][0]:>12,} {steps[n, 'new'][1]:>10,} {c:>15.2f} "
                f"{min(cpu[n, 'new']):>6.2f}-{max(cpu[n, 'new']):<6.2f} "
                f"{statistics.median(wall[n, 'new']):>7.2f} {c / ref:>11.2f}  {steps[n, 'new'][2]}")
        if args.before:
            o = statistics.median(cpu[n, "old"])
            line += f" {o:>9.2f} {c / o:>9.3f}  {steps[n, 'old'][2]}"
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
