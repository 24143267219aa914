#!/usr/bin/env python3
"""The coupled tiny pull-out with its DEM on 2 MPI ranks ([dem] ranks = 2),
through the launcher, against the same case on one rank (the same packing:
the stage's key does not hold the rank count).

The two runs sum each grain's forces in another order, so they agree to
round-off, and a granular run amplifies round-off (dem_solver/README.md,
"Several MPI ranks"). What is checked:

1. Until the flow amplifies it, the soil's force on the pipe
   (dem_interface.csv force_x) agrees to 1e-6 of the pipe force scale over
   the first 5 ms (measured 1e-12 to 1e-10 there on two packings; the two
   runs part later, near 14 ms, where a run on two OpenMP threads parts
   from one on one thread too).
2. The whole run: the peak pull force and the leading-end strain at the
   peak within 8 %, the curve of force against displacement within 5 % RMS
   of the peak. This 807-grain case's peak moves by up to 4 % under a mere
   change of the order of the force sums (measured on one packing: 2 OpenMP
   threads instead of 1 +0.1 %, 2, 3, 4 ranks +1.3, +1.0, -0.5 %; on
   another packing 2 ranks -3.8 %, the curves 0.8 and 1.6 % RMS): the
   bound is twice the largest. The tight checks of the decomposition are
   tests/dem_mpi's.
3. The DEM says it ran on 2 ranks, every output of a run on one rank is
   there (series, snapshots, dem_summary.json, dem_state.h5, the report),
   and the state file holds every grain once, in the order of their ids.

Usage: test_dem_ranks.py BIN_DIR CASE.toml WORK_DIR. Exit 77 (skipped) when
the build has no MPI launcher.
"""
import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np


def run(bin_dir: Path, case: Path, out: Path, ranks: int) -> str:
    command = [str(bin_dir / "fdcosim"), "run", str(case), "--out", str(out), "--set", f"dem.ranks={ranks}"]
    result = subprocess.run(command, capture_output=True, text=True, timeout=600)
    if result.returncode != 0:
        sys.exit(f"FAIL: {' '.join(command)} exited {result.returncode}:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}")
    return result.stdout + result.stderr


def series(path: Path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def main() -> int:
    bin_dir, case, work = Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3])
    if shutil.which("mpirun") is None:
        print("SKIP: no mpirun on PATH (the build's MPI launcher)")
        return 77
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    failures = []

    log_two = run(bin_dir, case, work / "two", 2)
    run(bin_dir, case, work / "one", 1)
    if "2 ranks, subdomains" not in log_two:
        failures.append("the DEM of the 2-rank run does not say it ran on 2 ranks")

    one, two = series(work / "one" / "dem_interface.csv"), series(work / "two" / "dem_interface.csv")
    if len(one["time"]) != len(two["time"]):
        failures.append(f"dem_interface.csv: {len(one['time'])} rows on one rank, {len(two['time'])} on two")
    else:
        scale = max(np.max(np.abs(one["force_x"])), 1.0)
        early = one["time"] < 0.005
        early_difference = np.max(np.abs(one["force_x"][early] - two["force_x"][early])) / scale
        print(f"force on the pipe over the first 5 ms: largest difference {early_difference:.3e} of {scale:.1f} N")
        if not early_difference <= 1e-6:
            failures.append(f"the first 5 ms differ by {early_difference:.3e} of the force scale (bound 1e-6)")

    summaries = {}
    for name in ("one", "two"):
        with open(work / name / "summary.json") as f:
            summaries[name] = json.load(f)
    for key, bound in (("peak_pull_force_N", 0.08), ("leading_end_strain_at_peak", 0.08)):
        a, b = summaries["one"][key], summaries["two"][key]
        relative = abs(b - a) / abs(a)
        print(f"{key}: one rank {a:.6g}, two ranks {b:.6g} ({100 * (b - a) / a:+.2f} %, bound {100 * bound:.0f} %)")
        if not relative <= bound:
            failures.append(f"{key} differs by {100 * relative:.2f} % (bound {100 * bound:.0f} %)")

    # the force-displacement curves (fe.h5's series) on a common grid of displacements
    def curve(name):
        with h5py.File(work / name / "fe.h5", "r") as f:
            return np.array(f["series/leading_end_displacement"]), np.array(f["series/pull_force"])
    (d1, f1), (d2, f2) = curve("one"), curve("two")
    grid = np.linspace(0.0, min(d1.max(), d2.max()), 101)
    # the displacement grows (the pull): interpolate on its running maximum
    rms = np.sqrt(np.mean((np.interp(grid, np.maximum.accumulate(d1), f1) -
                           np.interp(grid, np.maximum.accumulate(d2), f2)) ** 2))
    rms /= summaries["one"]["peak_pull_force_N"]
    print(f"force-displacement curves: RMS difference {100 * rms:.2f} % of the peak (bound 5 %)")
    if not rms <= 0.05:
        failures.append(f"the force-displacement curves differ by {100 * rms:.2f} % RMS (bound 5 %)")

    two_dir = work / "two"
    for name in ("dem_interface.h5", "dem_summary.json", "dem_state.h5", "report.md", "snapshots/particles.xdmf"):
        if not (two_dir / name).exists():
            failures.append(f"the 2-rank run has no {name}")
    with h5py.File(two_dir / "dem_state.h5", "r") as f:
        ids = np.array(f["/state/particles/id"])
    with h5py.File(work / "one" / "dem_state.h5", "r") as f:
        n_one = len(f["/state/particles/id"])
    if len(ids) != n_one or len(np.unique(ids)) != len(ids) or not np.all(np.diff(ids) > 0):
        failures.append(f"dem_state.h5 of the 2-rank run: {len(ids)} grains (one rank: {n_one}), "
                        "expected every grain once in the order of their ids")

    for failure in failures:
        print("FAIL:", failure)
    print("PASS" if not failures else f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
