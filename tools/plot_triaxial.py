#!/usr/bin/env python3
"""Plots a drained triaxial test run by fdcosim (scene "triaxial"): deviator
stress q and volumetric strain eps_v against axial strain eps_a, with the
Fraser River sand of the paper's Table 1 marked (phi = 45 deg, E = 40 MPa,
nu = 0.3) and the properties fdcosim read off the curves.

Usage:  tools/plot_triaxial.py RESULTS_DIR [--out triaxial.png]

RESULTS_DIR holds triaxial.h5 and summary.json as written by
`fdcosim-dem --case cases/triaxial_frs --out RESULTS_DIR`. Conventions:
compression positive, eps_v < 0 is dilation.
"""
import argparse
import json
import math
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Paper Table 1 (Fraser River sand, triaxial at 25 kPa confinement).
TABLE1_FRICTION_DEG = 45.0
TABLE1_YOUNGS_MODULUS_PA = 40e6
TABLE1_POISSON = 0.3


def deviator_at_friction(sigma3, friction_deg):
    """q = sigma3 (K_p - 1), K_p = (1 + sin phi) / (1 - sin phi) (Mohr-Coulomb)."""
    s = math.sin(math.radians(friction_deg))
    return sigma3 * ((1 + s) / (1 - s) - 1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results", help="folder with triaxial.h5 and summary.json")
    parser.add_argument("--out", help="PNG to write (default RESULTS/triaxial.png)")
    # what the pull-out's [report] command passes its report; accepted so a
    # case may pass the same here. The run's own summary.json already has
    # the case and its wall time
    parser.add_argument("--case-name", help=argparse.SUPPRESS)
    parser.add_argument("--wall-time", help=argparse.SUPPRESS)
    args = parser.parse_args()

    h5_path = os.path.join(args.results, "triaxial.h5")
    summary_path = os.path.join(args.results, "summary.json")
    for path in (h5_path, summary_path):
        if not os.path.exists(path):
            sys.exit("plot_triaxial: %s not found (run the triaxial scene first)" % path)
    with open(summary_path) as f:
        summary = json.load(f)
    with h5py.File(h5_path, "r") as f:
        h = f["shear"]
        eps_a = h["axial_strain"][:]
        eps_v = h["volumetric_strain"][:]
        q = h["deviator_stress"][:]
        sigma3 = h["lateral_stress"][:]
        q_contacts = h["love_weber_axial_stress"][:] - h["love_weber_lateral_stress"][:]

    confining = float(summary.get("confining_stress_Pa", sigma3.mean()))
    pct = 100.0 * eps_a
    fig, (ax_q, ax_v) = plt.subplots(2, 1, figsize=(7.5, 8.5), sharex=True)

    ax_q.plot(pct, q / 1e3, color="C0", label="fdcosim DEM (walls)")
    ax_q.plot(pct, q_contacts / 1e3, color="C0", alpha=0.35, lw=0.8, label="from contacts (Love-Weber)")
    q_table = deviator_at_friction(confining, TABLE1_FRICTION_DEG)
    ax_q.axhline(q_table / 1e3, color="k", ls="--", lw=1,
                 label="Table 1: $\\varphi$ = 45° (q = %.0f kPa)" % (q_table / 1e3))
    # Table 1's initial modulus as the initial tangent, drawn up to q_table/2.
    e_line = [0.0, 0.5 * q_table / TABLE1_YOUNGS_MODULUS_PA]
    ax_q.plot([100 * e for e in e_line], [TABLE1_YOUNGS_MODULUS_PA * e / 1e3 for e in e_line],
              color="k", ls=":", lw=1.5, label="Table 1: E = 40 MPa")
    e_sim = summary["youngs_modulus_Pa"]
    e_line = [0.0, 0.5 * q_table / e_sim]
    ax_q.plot([100 * e for e in e_line], [e_sim * e / 1e3 for e in e_line], color="C3", ls=":", lw=1.5,
              label="fdcosim: E = %.1f MPa" % (e_sim / 1e6))
    ax_q.plot([100 * summary["axial_strain_at_peak"]], [summary["peak_deviator_stress_Pa"] / 1e3], "o", color="C3",
              label="peak: $\\varphi$ = %.1f°, residual %.1f°" % (summary["peak_friction_angle_deg"],
                                                                 summary["residual_friction_angle_deg"]))
    ax_q.set_ylabel("deviator stress q = $\\sigma_1 - \\sigma_3$ (kPa)")
    ax_q.set_title("Drained triaxial, $\\sigma_3$ = %.0f kPa, %d particles" % (confining / 1e3, summary["n_particles"]))
    ax_q.grid(alpha=0.3)
    ax_q.legend(fontsize=8, loc="lower right")

    ax_v.plot(pct, 100 * eps_v, color="C1", label="fdcosim DEM")
    e_end = min(0.01, eps_a.max())
    ax_v.plot([0, 100 * e_end], [0, 100 * (1 - 2 * TABLE1_POISSON) * e_end], color="k", ls=":", lw=1.5,
              label="Table 1: $\\nu$ = 0.3 ($\\varepsilon_v = (1-2\\nu)\\varepsilon_a$)")
    ax_v.plot([], [], " ", label="fdcosim: $\\nu$ = %.2f, dilation $\\psi$ = %.1f°" %
              (summary["poisson_ratio"], summary["dilation_angle_deg"]))
    ax_v.set_xlabel("axial strain $\\varepsilon_a$ (%)")
    ax_v.set_ylabel("volumetric strain $\\varepsilon_v$ (%)  (< 0: dilation)")
    ax_v.grid(alpha=0.3)
    ax_v.legend(fontsize=8, loc="lower left")

    out = args.out or os.path.join(args.results, "triaxial.png")
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print("plot_triaxial: wrote %s" % out)


if __name__ == "__main__":
    main()
