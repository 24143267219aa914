"""The shear band around the pulled pipe: the grains' axial displacement
against their distance from the pipe surface, from two DEM snapshots.

The pipe drags the soil next to it; how far out the soil follows is the
thickness of the shear band, the zone where the grain size matters for the
interface's mobilisation. A zoned packing ([dem.shell], cases/pullout_quick)
puts the fine grains there, so its default thickness is this band's, measured
in the paper-resolution case (docs/validation.md, "Shear band").

The displacement of each grain since the pull start, less the bed's own
motion at its x (the mean of the grains beyond 0.15 m from the pipe, which
the drag pushes towards the front wall), is divided by the pipe's axial
displacement at the grain's x (the interface vertices of the two snapshots),
less the same: over the part of the pipe that moved at least a third of the
leading end's displacement, the profile is the fraction of the pipe's motion
relative to the bed that the soil follows, 1 moving with the pipe, 0 not.

Where the interface is weaker than the soil (its friction below the soil's),
the pipe slips past the first layer of grains, which then follows only a few
per cent of its motion, and the soil's own displacement decays away from it.
The band's thickness is where the profile has fallen to a quarter of its
value at the surface (the first ring): three quarters of the soil's dragged
motion lies within it. The distances to a half and a tenth are given too.
"""
import argparse
import json
import os
import sys

import numpy as np

BAND_FRACTION = 0.25    # the band ends where the profile falls to this fraction of the surface ring's
DECAY_FRACTIONS = (0.5, 0.25, 0.1)
MOVED_FRACTION = 1.0 / 3.0  # pipe sections counted: those moved >= 1/3 of the leading end
FAR_DISTANCE_M = 0.15  # grains this far from the pipe surface give the bed's own motion...
FAR_SLABS = 16         # ...in this many slabs along the box


def pipe_axial_displacement(start, pulled):
    """x of the interface vertices at the pull start and their axial
    displacement since, sorted by x (the pipe's own motion along its length)."""
    if start.get("interface") is None or pulled.get("interface") is None:
        return None
    x0, x1 = start["interface"], pulled["interface"]
    if len(x0) != len(x1):
        return None
    order = np.argsort(x0[:, 0])
    return x0[order, 0], (x1 - x0)[order, 0]


def shear_band(start, pulled, u, pipe, bin_width=None, max_distance=None):
    """The profile {distance_m, follow_fraction, grains} and the band's
    thickness_m (None where the profile never falls to BAND_FRACTION of its first ring)."""
    moved = pipe_axial_displacement(start, pulled)
    if moved is None:
        return None
    x_pipe, u_pipe = moved
    d50 = 2.0 * float(np.median(pulled["radius"]))
    bin_width = bin_width or 0.5 * d50
    # the grains' distance from the pipe surface where they were at the pull start, matched by id
    ids = start["id"]
    distance_of = np.full(max(ids.max(), pulled["id"].max()) + 1, np.nan)
    distance_of[ids] = np.hypot(start["position"][:, 1] - pipe["y"], start["position"][:, 2] - pipe["z"]) - pipe["radius"]
    distance = distance_of[pulled["id"]]
    x = pulled["position"][:, 0]
    local = np.interp(x, x_pipe, u_pipe, left=np.nan, right=np.nan)
    lead = float(np.nanmax(u_pipe))
    counted = np.isfinite(distance) & np.isfinite(u[:, 0]) & np.isfinite(local) & (local >= MOVED_FRACTION * lead)
    if not counted.any() or lead <= 0.0:
        return None
    # The bed as a whole also moves: the pipe's drag pushes it towards the
    # front wall, more near the front. That far-field motion, the mean of
    # the grains beyond FAR_DISTANCE_M in slabs along x, is taken off both.
    far = np.isfinite(distance) & np.isfinite(u[:, 0]) & (distance > FAR_DISTANCE_M)
    edges_x = np.linspace(np.nanmin(x), np.nanmax(x), FAR_SLABS + 1)
    centres_x, far_u = [], []
    for lo, hi in zip(edges_x[:-1], edges_x[1:]):
        inside = far & (x >= lo) & (x < hi)
        if inside.any():
            centres_x.append(0.5 * (lo + hi))
            far_u.append(float(u[inside, 0].mean()))
    background = np.interp(x, centres_x, far_u) if centres_x else np.zeros_like(x)
    fraction = (u[counted, 0] - background[counted]) / (local[counted] - background[counted])
    distance = distance[counted]
    max_distance = max_distance or float(distance.max())
    edges = np.arange(0.0, max_distance + bin_width, bin_width)
    centres, means, counts = [], [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (distance >= lo) & (distance < hi)
        if inside.sum() < 10:
            continue
        centres.append(0.5 * (lo + hi))
        means.append(float(fraction[inside].mean()))
        counts.append(int(inside.sum()))

    def where_falls_to(share):
        level = share * means[0] if means else 0.0
        for k in range(1, len(means)):
            if means[k] < level <= means[k - 1]:
                t = (means[k - 1] - level) / (means[k - 1] - means[k])
                return centres[k - 1] + t * (centres[k] - centres[k - 1])
        return None

    decay = {"%g" % f: where_falls_to(f) for f in DECAY_FRACTIONS}
    return {"distance_m": centres, "follow_fraction": means, "grains": counts,
            "thickness_m": where_falls_to(BAND_FRACTION), "decay_to_fraction_of_surface_m": decay,
            "criterion": "the soil's dragged motion falls to %g of the first ring's" % BAND_FRACTION,
            "surface_follow_fraction": means[0] if means else None,
            "pipe_length_counted_m": float(np.ptp(x_pipe[u_pipe >= MOVED_FRACTION * lead])),
            "d50_m": d50, "leading_end_displacement_m": pulled["leading_end_displacement"]}


def plot_shear_band(band, out, label=""):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    ax.plot(np.array(band["distance_m"]) * 1e3, band["follow_fraction"], "o-", ms=3, label=label or None)
    if band["surface_follow_fraction"]:
        ax.axhline(BAND_FRACTION * band["surface_follow_fraction"], color="k", lw=0.8, ls=":")
    if band["thickness_m"] is not None:
        ax.axvline(band["thickness_m"] * 1e3, color="C3", lw=0.8, ls="--",
                   label="band: %.0f mm (%.1f d50)" % (band["thickness_m"] * 1e3, band["thickness_m"] / band["d50_m"]))
    ax.set_xlabel("distance from the pipe surface at the pull start (mm)")
    ax.set_ylabel("grain axial displacement / pipe's")
    ax.set_title("Shear band at %.1f mm of pull" % (band["leading_end_displacement_m"] * 1e3))
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[1]:
        ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main():
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import pullout_report as report
    parser = argparse.ArgumentParser(description="Shear band of a pull-out run from its DEM snapshots.")
    parser.add_argument("results", help="results folder of a pull-out run (with snapshots/)")
    parser.add_argument("--at", type=float, default=report.SOIL_FIGURE_DISPLACEMENT_M,
                        help="leading-end displacement of the snapshot, m (default: the report's 14 mm)")
    parser.add_argument("--plot", help="write the profile's plot here")
    args = parser.parse_args()
    snapshots = report.load_snapshots(args.results)
    start = report.snapshot_at_pull_start(snapshots)
    if start is None:
        sys.exit("shear_band: %s has no pull-start snapshot" % args.results)
    pulled = report.snapshot_at_displacement(snapshots, args.at)
    pipe = report.pipe_geometry(start, args.results, {})
    band = shear_band(start, pulled, report.displacement_since(pulled, start), pipe)
    if band is None:
        sys.exit("shear_band: the snapshots of %s hold no interface to measure the pipe's motion" % args.results)
    for d, f, n in zip(band["distance_m"], band["follow_fraction"], band["grains"]):
        print("%7.1f mm  %6.3f  (%d grains)" % (d * 1e3, f, n))
    print("band thickness (%s): %s" % (band["criterion"], "%.1f mm" % (band["thickness_m"] * 1e3)
                                       if band["thickness_m"] is not None else "not reached"))
    for fraction, distance in band["decay_to_fraction_of_surface_m"].items():
        print("  falls to %s of the surface ring's at %s" % (fraction, "%.1f mm" % (distance * 1e3)
                                                              if distance is not None else "-"))
    if args.plot:
        plot_shear_band(band, args.plot)
    print(json.dumps({k: band[k] for k in ("thickness_m", "surface_follow_fraction", "d50_m",
                                            "pipe_length_counted_m")}))


if __name__ == "__main__":
    main()
