#!/usr/bin/env python3
"""Compares the wall stresses of a triaxial run with the Love-Weber stress of
its contacts, per axis, from triaxial.h5 and summary.json (fdcosim-dem
--case cases/triaxial_frs --out DIR).

The contact stress is the wall stress plus the moment of the particles'
unbalanced forces, exactly (dem_solver/include/fdcosim/dem/scenes/triaxial_cell.hpp),
so the two differ only where the sample is not in equilibrium. Printed per
axis x, y (lateral) and z (axial), over the compression after its first
0.1 % of axial strain:
  - the largest relative difference at one recorded instant and the
    strain where it happened;
  - its mean (the systematic part: the local damping's drag on the mean
    motion) and rms;
  - the largest difference of the means over windows of 0.1 % and 0.5 %
    of axial strain (2 and 10 ms at 0.5 /s: the slip events' inertia
    averages out over a few of their durations);
and, from summary.json, the identity's residual and the difference at rest
after the compression (rest_after_shear).

Usage:  tools/triaxial_stress_check.py RESULTS_DIR [RESULTS_DIR ...]
"""
import argparse
import json
import os
import sys

import h5py
import numpy as np


def window_max(values, strain, width):
    """Largest |mean| of `values` over windows of `width` axial strain."""
    n = max(1, int(round(width / np.median(np.diff(strain)))))
    if n >= len(values):
        return abs(values.mean())
    kernel = np.ones(n) / n
    return np.abs(np.convolve(values, kernel, "valid")).max()


def check(folder):
    with h5py.File(os.path.join(folder, "triaxial.h5"), "r") as f:
        g = f["shear"]
        strain = g["axial_strain"][:]
        walls = g["wall_stress"][:]
        contact = g["love_weber_stress"][:]
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    keep = strain > 1e-3
    print(f"{folder}: {summary['n_particles']} particles, rate {summary['axial_strain_rate_per_s']:g} /s, "
          f"{keep.sum()} samples to {100 * strain[-1]:.1f} % strain")
    print("| axis | largest (at strain) | mean | rms | over 0.1 % strain | over 0.5 % strain |")
    print("|---|---|---|---|---|---|")
    for axis, name in enumerate("xyz"):
        wall = 0.5 * (walls[:, 2 * axis] + walls[:, 2 * axis + 1])
        miss = (contact[:, axis] / wall - 1.0)[keep]
        worst = np.argmax(np.abs(miss))
        print(f"| {name} | {100 * miss[worst]:+.2f} % ({100 * strain[keep][worst]:.1f} %) | "
              f"{100 * miss.mean():+.2f} % | {100 * np.sqrt((miss ** 2).mean()):.2f} % | "
              f"{100 * window_max(miss, strain[keep], 1e-3):.2f} % | "
              f"{100 * window_max(miss, strain[keep], 5e-3):.2f} % |")
    print(f"identity residual (contact - unbalanced vs wall): {100 * summary['stress_balance_residual']:.3f} %")
    if "static_wall_vs_contact_stress_error" in summary:
        print(f"at rest after the compression (unbalanced force {summary['rest_after_shear_unbalanced_force']:.4f}): "
              f"walls {[round(v / 1e3, 2) for v in summary['rest_after_shear_wall_stress_Pa']]} kPa, "
              f"contacts {[round(v / 1e3, 2) for v in summary['rest_after_shear_love_weber_stress_Pa']]} kPa, "
              f"largest difference {100 * summary['static_wall_vs_contact_stress_error']:.2f} %")
    print()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results", nargs="+", help="folders with triaxial.h5 and summary.json")
    args = parser.parse_args()
    for folder in args.results:
        if not os.path.exists(os.path.join(folder, "triaxial.h5")):
            sys.exit(f"triaxial_stress_check: {folder}: no triaxial.h5 (expected a triaxial run's output folder)")
        check(folder)


if __name__ == "__main__":
    main()
