#!/usr/bin/python3
"""Physics regression (ctest -L long): the paper's trend that the convection
strength I falls with omega at fixed Gamma, from campaigns/regression.toml
(full 40-period runs, 4 seeds per point) under a real mpirun.

Usage: regression.py VIBROBED SOURCE_DIR WORK_DIR
"""
import os
import subprocess
import sys

import h5py
import numpy as np

vibrobed, source, work = sys.argv[1:4]
os.makedirs(work, exist_ok=True)
archive = os.path.join(work, "regression.h5")
for leftover in (archive, archive + ".lock", archive + ".partial"):
    if os.path.exists(leftover):
        os.remove(leftover)
ranks = str(os.cpu_count() + 1)
subprocess.run(["mpirun", "-n", ranks, vibrobed, "sweep", os.path.join(source, "campaigns/regression.toml"),
                "--out", archive, "--progress-interval", "30"], check=True)

with h5py.File(archive, "r") as f:
    status = f["cases/status"][:]
    assert (status == 2).all(), f"not every case finished: {status}"
    keys = f.attrs["axes"].decode().split("\n")
    grid = f["grid/params"][:]
    agg = {name: f["aggregates/" + name][:] for name in
           ("delta_z_mean", "delta_z_sem", "delta_z_n", "I_mean", "I_sem", "I_n")}

def row(gamma, omega):
    g = keys.index("drive.gamma")
    o = keys.index("drive.omega")
    hits = np.where((grid[:, g] == gamma) & (grid[:, o] == omega))[0]
    assert len(hits) == 1
    return hits[0]

print(f"{'Gamma':>6} {'omega':>6} {'Dc':>4}   {'delta z +- sem':>16}   {'I +- sem':>16}  n")
for gamma, omega in ((5.0, 3.0), (7.0, 3.0), (5.0, 5.0)):
    r = row(gamma, omega)
    print(f"{gamma:6.0f} {omega:6.0f} {30:4d}   {agg['delta_z_mean'][r]:7.2f} +- {agg['delta_z_sem'][r]:5.2f}"
          f"   {agg['I_mean'][r]:7.0f} +- {agg['I_sem'][r]:5.0f}  {agg['I_n'][r]}")
    assert agg["I_n"][r] >= 4 and agg["delta_z_n"][r] >= 4

ratio = agg["I_mean"][row(5.0, 3.0)] / agg["I_mean"][row(5.0, 5.0)]
print(f"I(Gamma 5, omega 3) / I(Gamma 5, omega 5) = {ratio:.2f} (paper's trend: must be >= 3)")
assert ratio >= 3.0, ratio
print("1 passed, 0 failed")
