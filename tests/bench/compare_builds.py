#!/usr/bin/python3
"""Two builds of core_bench side by side: is a change a speed regression?

Runs the BEFORE and AFTER core_bench binaries alternately (the order flips
every repetition), pinned to one core, REPS times each, and prints per
benchmark the median CPU time of each and the ratio after / before with the
range of each. CPU time, because the machine is shared: under load it is far
steadier than wall clock. Build each side as docs/PERFORMANCE.md says
(`-DVIBROBED_CORE_ONLY=ON`, Release, `build-perf`); for an older commit use a
git worktree:

  git worktree add /tmp/before REV && cmake -S /tmp/before -B /tmp/before/build-perf -G Ninja \\
      -DVIBROBED_CORE_ONLY=ON -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/before/build-perf --target core_bench
  tests/bench/compare_builds.py /tmp/before/build-perf/bench/core_bench build-perf/tests/bench/core_bench
"""

import argparse
import json
import shutil
import statistics
import subprocess
import sys

DEFAULT_FILTER = "BM_PaperCase40Periods|BM_Discs/n:(1000|4000|16000)/skin10:10/"


def run(binary: str, pattern: str, core: int) -> dict:
    cmd = [binary, f"--benchmark_filter={pattern}", "--benchmark_format=json"]
    if shutil.which("taskset"):
        cmd = ["taskset", "-c", str(core)] + cmd
    out = subprocess.run(cmd, capture_output=True, text=True, check=True, timeout=3600).stdout
    return {b["name"]: (b["cpu_time"], b["time_unit"]) for b in json.loads(out)["benchmarks"]}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("before", help="core_bench of the reference build")
    p.add_argument("after", help="core_bench of the build to judge")
    p.add_argument("--filter", default=DEFAULT_FILTER, help=f"benchmark regex (default {DEFAULT_FILTER!r})")
    p.add_argument("--reps", type=int, default=5, help="runs of each (default 5)")
    p.add_argument("--core", type=int, default=1, help="the core to pin to (default 1)")
    args = p.parse_args(argv)
    sides = {"before": args.before, "after": args.after}
    times: dict[str, dict[str, list[float]]] = {"before": {}, "after": {}}
    units: dict[str, str] = {}
    for rep in range(args.reps):
        order = list(sides) if rep % 2 == 0 else list(reversed(list(sides)))
        for side in order:
            for name, (cpu, unit) in run(sides[side], args.filter, args.core).items():
                times[side].setdefault(name, []).append(cpu)
                units[name] = unit
        print(f"repetition {rep + 1} of {args.reps} done", file=sys.stderr)
    missing = sorted(set(times["before"]) ^ set(times["after"]))
    if missing:
        print(f"compare_builds: benchmarks in only one build: {', '.join(missing)}", file=sys.stderr)
    print(f"{'benchmark':46s} {'before':>12s} {'after':>12s} {'after/before':>13s}  ranges")
    for name in sorted(set(times["before"]) & set(times["after"])):
        a, b = (statistics.median(times[s][name]) for s in ("before", "after"))
        ranges = "  ".join(f"{s} {min(times[s][name]):.4g}-{max(times[s][name]):.4g}" for s in ("before", "after"))
        print(f"{name:46s} {a:10.4g}{units[name]:>2s} {b:10.4g}{units[name]:>2s} {b / a:13.3f}  {ranges}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
