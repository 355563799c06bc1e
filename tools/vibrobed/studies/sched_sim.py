"""Discrete-event simulator of the vibrobed campaign scheduler.

One master rank hands cases to P - 1 workers, longest expected cost first; a
worker runs its case, writes its rows to the shared archive, and reports back.
The master handles one message at a time (t_master per case), messages take
`latency` each way, and the archive is modelled as `fs_servers` servers of
t_write per case (1 = every write serialised: the pessimistic shared-file case).

Case costs are drawn from a measured archive (its cases/wall_s, resampled) or a
log-normal. Prints the efficiency sum(cost) / (P x makespan) and what limits it.

  python3 -m vibrobed.studies.sched_sim --archive out/quick.h5
  python3 -m vibrobed.studies.sched_sim --mean-cost 3 --t-master 20e-6 --t-write 2e-3
"""
import argparse
import heapq
import math
import sys

import numpy as np


def simulate(costs, ranks, t_master, latency, t_write, fs_servers, longest_first=True):
    workers = ranks - 1
    order = np.argsort(-costs, kind="stable") if longest_first else np.arange(len(costs))
    queue = list(costs[order])
    queue.reverse()  # pop() from the end = next case
    master_free = 0.0
    fs_free = [0.0] * fs_servers
    heapq.heapify(fs_free)
    events = []  # (time a done message reaches the master, worker)
    # Initial dispatch: the master sends one case to each worker in turn.
    t = 0.0
    for w in range(min(workers, len(queue))):
        t += t_master
        heapq.heappush(events, (t + latency, w, queue.pop()))
    # events here hold the start time of a case on a worker; convert to done times.
    running = []
    for start, w, cost in events:
        end = start + cost
        fs = heapq.heappop(fs_free)
        write_end = max(end, fs) + t_write
        heapq.heappush(fs_free, write_end)
        heapq.heappush(running, (write_end + latency, w))
    master_free = t
    makespan = 0.0
    while running:
        arrive, w = heapq.heappop(running)
        handled = max(arrive, master_free) + t_master
        master_free = handled
        makespan = max(makespan, arrive - latency)
        if queue:
            cost = queue.pop()
            start = handled + latency
            fs = heapq.heappop(fs_free)
            write_end = max(start + cost, fs) + t_write
            heapq.heappush(fs_free, write_end)
            heapq.heappush(running, (write_end + latency, w))
    return float(np.sum(costs)) / (ranks * makespan), makespan


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m vibrobed.studies.sched_sim", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--archive", help="take case costs from this archive's cases/wall_s")
    ap.add_argument("--mean-cost", type=float, default=3.0, help="mean case cost in s (log-normal)")
    ap.add_argument("--cost-spread", type=float, default=0.5, help="log-normal sigma")
    ap.add_argument("--t-master", type=float, default=20e-6, help="master CPU per case, s")
    ap.add_argument("--latency", type=float, default=5e-6, help="one-way message latency, s")
    ap.add_argument("--t-write", type=float, default=2e-3, help="archive write per case, s")
    ap.add_argument("--fs-servers", type=int, default=1, help="concurrent archive writes the file system sustains")
    ap.add_argument("--ranks", type=int, nargs="+", default=[64, 256, 1024, 4096])
    ap.add_argument("--cases", type=int, nargs="+", default=[1000, 10000, 100000, 1000000])
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)

    rng = np.random.default_rng(args.seed)
    measured = None
    if args.archive:
        import h5py
        with h5py.File(args.archive, "r") as f:
            wall = f["cases/wall_s"][:]
        measured = wall[np.isfinite(wall) & (wall > 0)]
        if len(measured) == 0:
            print(f"sched_sim: {args.archive} has no finished cases", file=sys.stderr)
            return 2
        print(f"case costs: {len(measured)} measured cases, mean {measured.mean():.3f} s, "
              f"min {measured.min():.3f} s, max {measured.max():.3f} s")
    mean = measured.mean() if measured is not None else args.mean_cost
    print(f"model: t_master {args.t_master * 1e6:.1f} us, latency {args.latency * 1e6:.1f} us, "
          f"t_write {args.t_write * 1e3:.2f} ms on {args.fs_servers} archive server(s)")
    print(f"limits: master saturates at ~{mean / args.t_master:,.0f} workers; "
          f"archive at ~{args.fs_servers * mean / args.t_write:,.0f} workers")
    print("efficiency = sum of case costs / (ranks x makespan), longest first")
    header = "cases \\ ranks " + "".join(f"{r:>10d}" for r in args.ranks)
    print(header)
    for n in args.cases:
        if measured is not None:
            costs = rng.choice(measured, size=n, replace=True)
        else:
            sigma = args.cost_spread
            costs = rng.lognormal(math.log(mean) - sigma * sigma / 2, sigma, size=n)
        row = f"{n:>13d} "
        for r in args.ranks:
            eff, _ = simulate(costs, r, args.t_master, args.latency, args.t_write, args.fs_servers)
            row += f"{100 * eff:9.1f}%"
        print(row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
