#!/usr/bin/env python3
"""Report of a pull-out run: summary.json, report.md and PNG plots with the
paper's values drawn on the same axes (Figures 9-14 and Table 3), and the soil
around the pipe from the DEM snapshots (Figures 15-16).

usage: tools/pullout_report.py RESULTS_DIR [--case-name NAME] [--wall-time S] [--compare DIR ...]

--compare DIR draws another run's curves on the force and strain plots and
adds its peak to report.md: the same case with the Kondner pipe, or at half
the pull speed (the quasi-static check), e.g.
    tools/pullout_report.py results/quick --compare results/quick_kondner

Reads what the run wrote in RESULTS_DIR (see load_run below) and writes
summary.json, report.md and plots/*.png there. The numbers are the solvers':
the FE's fe_summary.json (peak, eq. 15, Table 3's pressures, the front/mid
strain ratio; fe_solver/include/fdcosim/fe/pullout_summary.hpp) and the
DEM's dem_summary.json (the soil stress along the box;
dem_solver/include/fdcosim/dem/scenes/soil_stress_summary.hpp), merged into
summary.json with the numbers read from the other files of the run.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import energy_balance  # noqa: E402
import paper_reference as paper  # noqa: E402
import shear_band  # noqa: E402

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def finish(fig, axes, out, legend_size=None):
    """Grid, legend and save: the same for every figure of the report."""
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=legend_size)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def plot_force_displacement(series, out, others=()):
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(series["displacement"] * 1e3, series["force"] / 1e3, label="fdcosim")
    for k, other in enumerate(others):
        ax.plot(other["series"]["displacement"] * 1e3, other["series"]["force"] / 1e3, linestyle="--",
                color="C%d" % (k + 3), label=other["label"])
    ax.plot([paper.PAPER_PEAK_DISPLACEMENT_M * 1e3], [paper.PAPER_PEAK_FORCE_N / 1e3], "s",
            label="paper FE-DE peak (Fig. 8)")
    ax.plot([paper.MEASURED_PEAK_DISPLACEMENT_M * 1e3], [paper.MEASURED_PEAK_FORCE_N / 1e3], "o",
            label="measured peak (Fig. 8)")
    ax.set_xlabel("leading-end displacement (mm)")
    ax.set_ylabel("pull-out force (kN)")
    finish(fig, [ax], out, legend_size=7 if others else None)


def plot_strain(series, out, others=()):
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.2))
    a.plot(series["force"] / 1e3, series["strain"] * 1e6, label="fdcosim")
    b.plot(series["displacement"] * 1e3, series["strain"] * 1e6, label="fdcosim")
    for k, other in enumerate(others):
        style = dict(linestyle="--", color="C%d" % (k + 3), label=other["label"])
        a.plot(other["series"]["force"] / 1e3, other["series"]["strain"] * 1e6, **style)
        b.plot(other["series"]["displacement"] * 1e3, other["series"]["strain"] * 1e6, **style)
    a.plot([paper.PAPER_PEAK_FORCE_N / 1e3], [paper.PAPER_PEAK_STRAIN * 1e6], "s", label="paper (Fig. 9)")
    a.plot([paper.MEASURED_PEAK_FORCE_N / 1e3], [paper.MEASURED_PEAK_STRAIN * 1e6], "o", label="measured (Fig. 9)")
    a.set_xlabel("pull-out force (kN)")
    a.set_ylabel("leading-end axial strain (µε)")
    b.plot([paper.PAPER_PEAK_DISPLACEMENT_M * 1e3], [paper.PAPER_PEAK_STRAIN * 1e6], "s", label="paper (Fig. 10)")
    b.plot([paper.MEASURED_PEAK_DISPLACEMENT_M * 1e3], [paper.MEASURED_PEAK_STRAIN * 1e6], "o",
           label="measured (Fig. 10)")
    b.set_xlabel("leading-end displacement (mm)")
    b.set_ylabel("leading-end axial strain (µε)")
    finish(fig, [a, b], out, legend_size=7 if others else None)


def plot_profiles(profiles, out):
    """Figures 11-12: axial displacement and strain along the pipe."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    for p in profiles:
        label = "U_x = %.1f mm" % (p["leading_displacement"] * 1e3)
        a.plot(p["x"], p["axial_displacement"] * 1e3, label=label)
        b.plot(p["axial_strain_x"], p["axial_strain"] * 1e6, label=label)
    b.plot([profiles[-1]["x"].max()], [paper.PAPER_FRONT_STRAIN_14MM * 1e6], "s", label="paper front, 14 mm (Fig. 12)")
    b.plot([0.5 * profiles[-1]["x"].max()], [paper.PAPER_MID_STRAIN_14MM * 1e6], "D", label="paper mid, 14 mm (Fig. 12)")
    a.set_xlabel("x along the pipe (m)")
    a.set_ylabel("axial displacement (mm)")
    b.set_xlabel("x along the pipe (m)")
    b.set_ylabel("axial strain (µε)")
    finish(fig, [a, b], out, legend_size=8)


def plot_transverse(profile, out):
    """Figure 13: transverse (Y) displacement at the circumference locations."""
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for name, values in profile["transverse"].items():
        ax.plot(profile["x"], values * 1e3, label=name)
    ax.set_title("transverse displacement at U_x = %.1f mm" % (profile["leading_displacement"] * 1e3))
    ax.set_xlabel("x along the pipe (m)")
    ax.set_ylabel("Y displacement (mm)")
    finish(fig, [ax], out)


def plot_pressures(pressures, out):
    """Table 3: initial pressure around the pipe, per location and zone."""
    fig, ax = plt.subplots(figsize=(7, 4.2))
    x = np.arange(len(paper.LOCATIONS))
    ax.plot(x, [paper.HOEG_PA[l] / 1e3 for l in paper.LOCATIONS], "k-", lw=2, label="Hoeg (Table 3)")
    for i, zone in enumerate(paper.ZONES):
        ax.plot(x, [paper.PAPER_ZONES_PA[l][i] / 1e3 for l in paper.LOCATIONS], "--", alpha=0.6,
                label="paper %s" % zone)
        if zone in pressures:
            ax.plot(x, [pressures[zone][l] / 1e3 for l in paper.LOCATIONS], "o-", label="fdcosim %s" % zone)
    ax.set_xticks(x)
    ax.set_xticklabels(paper.LOCATIONS, rotation=15)
    ax.set_ylabel("initial pressure (kPa)")
    finish(fig, [ax], out, legend_size=8)


def plot_force_per_length(series, pipe_length, asce, out):
    """Figure 14: pull-out force per unit length beside ASCE 1984 (eq. 15,
    the FE's value for the run's pipe)."""
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(series["displacement"] * 1e3, series["force"] / pipe_length / 1e3, label="fdcosim")
    ax.axhline(asce / 1e3, color="k", ls="--", label="ASCE 1984, eq. 15: %.2f kN/m" % (asce / 1e3))
    ax.plot([paper.PAPER_PEAK_DISPLACEMENT_M * 1e3], [paper.PAPER_PEAK_FORCE_PER_LENGTH / 1e3], "s",
            label="paper peak (Fig. 14)")
    ax.set_xlabel("leading-end displacement (mm)")
    ax.set_ylabel("pull-out force per length (kN/m)")
    finish(fig, [ax], out, legend_size=8)


# ----------------------------------------------------------------- reading

LINE_OF_LOCATION = {"crown": "crown", "springline": "springline", "invert": "invert"}


def read_json(path, what):
    """A solver's summary file; exits naming it when the run wrote none."""
    try:
        with open(path) as fh:
            return json.load(fh)
    except FileNotFoundError:
        sys.exit("pullout_report: %s is missing (%s); a run of this version writes it at its end" % (path, what))


def load_fe_summary(results):
    """The FE's numbers of the run (fe_summary.json)."""
    return read_json(os.path.join(results, "fe_summary.json"), "the FE's summary of the run")


def load_run(results):
    """The FE results (fe.h5, fe_solver/include/fdcosim/fe/results_writer.hpp)."""
    import h5py
    path = os.path.join(results, "fe.h5")
    with h5py.File(path, "r") as h5:
        s = h5["series"]
        series = {"time": s["time"][()], "displacement": s["leading_end_displacement"][()],
                  "force": s["pull_force"][()], "strain": s["gauge_strain"][()]}
        run = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in h5["run"].attrs.items()} if "run" in h5 else {}
        profiles = []
        for name in sorted(h5["profiles"].keys()) if "profiles" in h5 else []:
            g = h5["profiles"][name]
            crown = g["crown"]
            profiles.append({
                "label": name,
                "leading_displacement": float(g.attrs["leading_end_displacement"]),
                "x": crown["x"][()],
                "axial_displacement": crown["ux"][()],
                "axial_strain_x": crown["x_mid"][()],
                "axial_strain": crown["axial_strain"][()],
                "transverse": {line: g[line]["uy"][()] for line in
                               ("crown", "springline", "invert", "springline_negative_y") if line in g},
            })
    return series, profiles, run


# ----------------------------------------------------------------- soil

# The soil figures of the paper are at 14 mm of pull (Figures 15 and 16b).
SOIL_FIGURE_DISPLACEMENT_M = paper.PAPER_PEAK_DISPLACEMENT_M
# The front of the box drawn large in Figure 15: where most soil moves.
ZOOM_LENGTH_M = 1.0


def load_snapshots(results):
    """The DEM particle snapshots (dem_solver/include/fdcosim/dem/io/output.hpp),
    in the order written, or [] when the run wrote none ([dem.output]
    snapshots = false). Older runs lack /particles/displacement and
    /contacts/slots: the displacement is then taken from the first snapshot
    by particle id, and the contact slots from the ids."""
    import glob
    import h5py
    snapshots = []
    for path in sorted(glob.glob(os.path.join(results, "snapshots", "particles_*.h5"))):
        with h5py.File(path, "r") as h5:
            p, c = h5["particles"], h5["contacts"]
            attrs = dict(p.attrs)
            reason = attrs.get("reason", b"")
            snap = {
                "file": os.path.relpath(path, results),
                "time": float(attrs.get("time", float("nan"))),
                "reason": reason.decode() if isinstance(reason, bytes) else str(reason),
                "leading_end_displacement": float(attrs.get("leading_end_displacement", float("nan"))),
                "position": p["position"][()].reshape(-1, 3), "radius": p["radius"][()],
                "id": p["id"][()].astype(np.int64),
                "displacement": p["displacement"][()].reshape(-1, 3) if "displacement" in p else None,
                "normal_force": c["normal_force"][()],
            }
            snap["interface"] = h5["interface"]["position"][()].reshape(-1, 3) if "interface" in h5 else None
            snap["has_network_grid"] = "slots" in c
            if "slots" in c:
                snap["slots"] = c["slots"][()].reshape(-1, 2).astype(np.int64)
            else:
                slot_of_id = np.empty(snap["id"].max() + 1, dtype=np.int64)
                slot_of_id[snap["id"]] = np.arange(len(snap["id"]))
                snap["slots"] = slot_of_id[c["ids"][()].reshape(-1, 2).astype(np.int64)]
        snapshots.append(snap)
    if snapshots and snapshots[0]["displacement"] is None:
        first = snapshots[0]
        first_position = np.full((first["id"].max() + 1, 3), np.nan)
        first_position[first["id"]] = first["position"]
        for snap in snapshots:
            known = snap["id"] < len(first_position)
            u = np.full_like(snap["position"], np.nan)
            u[known] = snap["position"][known] - first_position[snap["id"][known]]
            snap["displacement"] = u
    return snapshots


def snapshot_at_displacement(snapshots, displacement):
    """The snapshot whose leading-end displacement is nearest `displacement`;
    the last one when none records it (older runs)."""
    labelled = [s for s in snapshots if not math.isnan(s["leading_end_displacement"])]
    if not labelled:
        return snapshots[-1]
    return min(labelled, key=lambda s: abs(s["leading_end_displacement"] - displacement))


def snapshot_at_pull_start(snapshots):
    """The state before the pull (Figure 16a): the pull-start snapshot, else
    the first with contacts, else None (older runs whose first snapshot was
    written before the contacts were computed)."""
    for s in snapshots:
        if "pull_start" in s["reason"]:
            return s
    with_contacts = [s for s in snapshots if len(s["normal_force"]) and s is not snapshots[-1]]
    return with_contacts[0] if with_contacts else None


def pipe_geometry(snap, results, run):
    """Axis (y, z), outer radius and x extent of the pipe where it is at the
    snapshot: from the interface vertices the snapshot holds; for older runs
    the FE mesh (its own frame) placed on the axis of the box, where the
    pull-out cases put it."""
    import h5py
    radius = 0.5 * float(run.get("outside_diameter", paper.PIPE_OUTER_DIAMETER_M))
    if snap["interface"] is not None:
        xyz = snap["interface"]
        return {"y": 0.5 * (xyz[:, 1].max() + xyz[:, 1].min()), "z": 0.5 * (xyz[:, 2].max() + xyz[:, 2].min()),
                "radius": radius, "x0": xyz[:, 0].min(), "x1": xyz[:, 0].max()}
    with h5py.File(os.path.join(results, "fe.h5"), "r") as h5:
        x = h5["mesh"]["points"][()][:, 0]
    p = snap["position"]
    return {"y": 0.5 * (p[:, 1].min() + p[:, 1].max()), "z": 0.5 * (p[:, 2].min() + p[:, 2].max()),
            "radius": radius, "x0": x.min(), "x1": x.max()}


def displacement_since(snap, reference):
    """Displacement of the grains of `snap` since `reference` (both measured
    from the first snapshot), matched by particle id: the motion the pull
    caused, without the settling of the hold before it (Figure 15)."""
    if reference is None or reference is snap:
        return snap["displacement"]
    by_id = np.full((max(snap["id"].max(), reference["id"].max()) + 1, 3), np.nan)
    by_id[reference["id"]] = reference["displacement"]
    return snap["displacement"] - by_id[snap["id"]]


def median_diameter(snapshot):
    return 2.0 * float(np.median(snapshot["radius"]))


def snapshot_title(snap):
    u = snap["leading_end_displacement"]
    return ("U_x = %.1f mm" % (u * 1e3) if not math.isnan(u) else "t = %.3f s" % snap["time"])


def plot_soil_displacement(snap, u, since, pipe, out):
    """Figure 15: axial soil displacement in the vertical x-z slab through the
    pipe axis, |y - y_axis| < 2 d50; the whole box, and its front (the whole
    of a short box) with arrows of (u_x, u_z), where the paper sees the motion
    turn upward."""
    from matplotlib.collections import EllipseCollection
    d50 = median_diameter(snap)
    x, r = snap["position"], snap["radius"]
    slab = (np.abs(x[:, 1] - pipe["y"]) < 2.0 * d50) & np.isfinite(u[:, 0])
    ux_mm = u[slab, 0] * 1e3
    limit = max(float(np.percentile(np.abs(ux_mm), 99)), 1e-3)
    back, front = x[:, 0].min() - d50, x[:, 0].max() + d50
    x_end = max(front, pipe["x1"]) + d50
    zoom_length = min(ZOOM_LENGTH_M, x_end - back)
    ranges = [(x_end - zoom_length, x_end)]
    if x_end - back > 1.5 * ZOOM_LENGTH_M:
        ranges.insert(0, (back, x_end))
    fig, axes = plt.subplots(len(ranges), 1, figsize=(12, 7.5 if len(ranges) == 2 else 6.5), squeeze=False,
                             gridspec_kw={"height_ratios": [1, 2.2][-len(ranges):]}, layout="constrained")
    axes = axes[:, 0]
    for ax, x_range in zip(axes, ranges):
        circles = EllipseCollection(2 * r[slab], 2 * r[slab], np.zeros(slab.sum()), units="xy",
                                    offsets=x[slab][:, [0, 2]], transOffset=ax.transData, cmap="coolwarm",
                                    edgecolors="none")
        circles.set_array(ux_mm)
        circles.set_clim(-limit, limit)
        ax.add_collection(circles)
        ax.add_patch(plt.Rectangle((pipe["x0"], pipe["z"] - pipe["radius"]), pipe["x1"] - pipe["x0"],
                                   2 * pipe["radius"], fill=False, ec="k", lw=1.2))
        ax.set_xlim(*x_range)
        ax.set_ylim(x[:, 2].min() - d50, x[:, 2].max() + d50)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m), pulled towards +x")
        ax.set_ylabel("z (m)")
    zoom = axes[-1]
    moving = slab & (x[:, 0] > ranges[-1][0]) & (np.linalg.norm(u[:, [0, 2]], axis=1) > 0.1 * limit * 1e-3)
    if moving.any():
        zoom.quiver(x[moving, 0], x[moving, 2], u[moving, 0], u[moving, 2], angles="xy", scale_units="xy",
                    scale=limit * 1e-3 / (0.8 * d50), width=0.002, color="k", alpha=0.7)
    axes[0].set_title("soil axial displacement at %s since %s\nslab |y - y_axis| < 2 d50 (paper Figure 15)"
                      % (snapshot_title(snap), since))
    zoom.set_xlabel("x (m), pulled towards +x; arrows (u_x, u_z), %.1f mm drawn as 0.8 d50" % limit)
    fig.colorbar(circles, ax=list(axes), label="u_x (mm)", shrink=0.6)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def network_in_slab(snap, axis, lower, upper):
    """Contacts whose branch centre lies in lower <= coordinate `axis` < upper:
    the two end points (K x 2 x 3) and the normal forces."""
    ends = snap["position"][snap["slots"]]
    centre = ends.mean(axis=1)[:, axis]
    inside = (centre >= lower) & (centre < upper)
    return ends[inside], snap["normal_force"][inside]


def plot_contact_network(frames, pipe, out):
    """Figure 16: the contact-force network, lines between particle centres
    with width proportional to the normal force, in y-z cross-sections (a
    slab of 3 d50 of x near the front, where most soil moves, and one at
    mid-length), before the pull and at 14 mm. One width scale for all
    panels, so that widths compare between them."""
    from matplotlib.collections import LineCollection
    d50 = median_diameter(frames[-1][1])
    front = frames[-1][1]["position"][:, 0].max()
    middle = 0.5 * (frames[-1][1]["position"][:, 0].min() + front)
    slabs = [("front, x in [%.2f, %.2f] m" % (front - 4 * d50, front - d50), front - 4 * d50, front - d50),
             ("mid-length, x in [%.2f, %.2f] m" % (middle - 1.5 * d50, middle + 1.5 * d50),
              middle - 1.5 * d50, middle + 1.5 * d50)]
    panels = [[network_in_slab(snap, 0, lo, hi) for _, lo, hi in slabs] for _, snap in frames]
    largest = max([f.max() for row in panels for _, f in row if len(f)] + [1e-30])
    fig, axes = plt.subplots(len(frames), len(slabs), figsize=(5.2 * len(slabs), 5.0 * len(frames)),
                             squeeze=False)
    for i, (label, snap) in enumerate(frames):
        for j, (slab_label, _, _) in enumerate(slabs):
            ax = axes[i][j]
            ends, force = panels[i][j]
            ax.add_collection(LineCollection(ends[:, :, 1:], linewidths=0.1 + 3.0 * force / largest, colors="k"))
            ax.add_patch(plt.Circle((pipe["y"], pipe["z"]), pipe["radius"], fill=False, ec="tab:red", lw=1.5))
            p = snap["position"]
            ax.set_xlim(p[:, 1].min() - d50, p[:, 1].max() + d50)
            ax.set_ylim(p[:, 2].min() - d50, p[:, 2].max() + d50)
            ax.set_aspect("equal")
            ax.set_title("%s (%s)\n%s, %d contacts" % (label, snapshot_title(snap), slab_label, len(force)),
                         fontsize=9)
            ax.set_xlabel("y (m)")
            ax.set_ylabel("z (m)")
    fig.suptitle("contact normal forces, line width ∝ F_N (widest %.0f N), paper Figure 16" % largest)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def soil_summary(start, at_14, u, pipe):
    """Numbers behind the two figures: the axial soil displacement within
    2 d50 of the pipe surface over the front and the rear quarter of the pipe
    (Figure 15: most soil moves near the front, none near the far end), and
    the mean normal force of the contacts within 2 d50 of the pipe surface in
    the front quarter before the pull and at 14 mm (Figure 16: they grow in
    zone A, near the front)."""
    def near_pipe(points, d50):
        return np.hypot(points[:, 1] - pipe["y"], points[:, 2] - pipe["z"]) < pipe["radius"] + 2 * d50

    quarter = 0.25 * (pipe["x1"] - pipe["x0"])
    d50 = median_diameter(at_14)
    x = at_14["position"]
    close = near_pipe(x, d50) & np.isfinite(u[:, 0])
    front = close & (x[:, 0] > pipe["x1"] - quarter)
    rear = close & (x[:, 0] < pipe["x0"] + quarter)
    summary = {"snapshot": at_14["file"], "leading_end_displacement_m": at_14["leading_end_displacement"],
               "mean_axial_displacement_near_pipe_front_quarter_m": float(u[front, 0].mean()) if front.any() else None,
               "mean_axial_displacement_near_pipe_rear_quarter_m": float(u[rear, 0].mean()) if rear.any() else None}

    def front_contact_force(snap):
        ends = snap["position"][snap["slots"]]
        centre = ends.mean(axis=1)
        zone = near_pipe(centre, d50) & (centre[:, 0] > pipe["x1"] - quarter)
        return float(snap["normal_force"][zone].mean()) if zone.any() else None

    summary["mean_contact_normal_force_near_pipe_front_quarter_N"] = {
        "pull_start": front_contact_force(start) if start else None, "at_snapshot": front_contact_force(at_14)}
    return summary


def plot_slab_stresses(frames, pull_force, section, out):
    """sigma_xx, sigma_yy, sigma_zz of the soil in slabs along the box (the
    DEM's, slab_stress.hpp), before the pull (dashed) and pulled (solid), with
    the pull force over the box section: what the frictionless box's front
    wall must carry."""
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    colours = {"xx": "C3", "yy": "C0", "zz": "C2"}
    for label, stresses, style in frames:
        for name in ("xx", "yy", "zz"):
            ax.plot(stresses["x_centre"], np.asarray(stresses[name]) / 1e3, style, color=colours[name], marker="o", ms=3,
                    label="σ_%s, %s" % (name, label))
    if pull_force is not None:
        ax.axhline(pull_force / section / 1e3, color="k", lw=0.8, ls=":",
                   label="pull force / box section = %.1f kPa" % (pull_force / section / 1e3))
    ax.set_xlabel("x along the box (m); the pipe is pulled towards x_max")
    ax.set_ylabel("slab-average stress (kPa), compression +")
    ax.set_title("Soil stress along the box (Love-Weber, slabs of the section less the pipe)")
    finish(fig, [ax], out, legend_size=7)


def slab_stress_summary(results, at_14, series, plots):
    """The DEM's slab stresses before the pull and at the snapshot nearest
    14 mm (dem_summary.json), their plot and report lines; None when the run
    wrote none. The pull force over the box section, the reference line, is
    the FE's pull force where the DEM's pulled state was taken."""
    dem_summary = os.path.join(results, "dem_summary.json")
    if not os.path.isfile(dem_summary):
        return [], None
    summary = dict(read_json(dem_summary, "the DEM's summary of the run")["stress_along_box"])
    pulled, before = summary["pulled"], summary.get("before_pull")
    frames = [("before the pull", before, "--")] if before else []
    frames.append((snapshot_title(at_14), pulled, "-"))
    force = float(np.interp(summary["pulled_leading_end_displacement_m"], series["displacement"], series["force"]))
    section = summary["box_section_m2"]
    summary["pull_force_over_section_Pa"] = force / section
    plot_slab_stresses(frames, force, section, os.path.join(plots, "soil_stress_along_box.png"))
    lines = ["Soil stress along the box (Love-Weber average of the grain contacts in 8 slabs of the whole "
             "section less the pipe; the DEM's, `dem_summary.json`). The walls are frictionless, so only the front wall holds the soil "
             "against the pipe's drag: near the front σ_xx approaches the pull force over the box section. "
             "In the front slab at %s: σ_xx %.1f, σ_yy %.1f, σ_zz %.1f kPa%s; pull force / section %.1f kPa."
             % (snapshot_title(at_14), pulled["xx"][-1] / 1e3, pulled["yy"][-1] / 1e3, pulled["zz"][-1] / 1e3,
                "" if before is None else " (before the pull %.1f, %.1f, %.1f)" % (
                    before["xx"][-1] / 1e3, before["yy"][-1] / 1e3, before["zz"][-1] / 1e3),
                force / section / 1e3), "",
             "![soil stress along the box](plots/soil_stress_along_box.png)", ""]
    return lines, summary


def write_soil_figures(results, run, plots, series):
    """Figures 15 and 16 from the DEM snapshots: the report's lines, and the
    summary's numbers (None when the run wrote no snapshots)."""
    snapshots = load_snapshots(results)
    if not snapshots:
        return ["", "## Soil around the pipe (Figures 15-16)", "",
                "Not drawn: the run wrote no particle snapshots (`[dem.output] snapshots = false`)."], None
    at_14 = snapshot_at_displacement(snapshots, SOIL_FIGURE_DISPLACEMENT_M)
    start = snapshot_at_pull_start(snapshots)
    pipe = pipe_geometry(at_14, results, run)
    since = "the pull start" if start else "the first snapshot"
    u = displacement_since(at_14, start)
    plot_soil_displacement(at_14, u, since, pipe, os.path.join(plots, "soil_displacement.png"))
    frames = ([("before the pull", start)] if start else []) + [("pulled", at_14)]
    plot_contact_network(frames, pipe_geometry(start or at_14, results, run), os.path.join(plots, "contact_network.png"))
    summary = soil_summary(start, at_14, u, pipe)
    summary["displacement_since"] = since
    front, rear = (summary["mean_axial_displacement_near_pipe_front_quarter_m"],
                   summary["mean_axial_displacement_near_pipe_rear_quarter_m"])
    lines = ["", "## Soil around the pipe (Figures 15-16)", "",
             "Soil displacement field at %s (%s; paper Figure 15 at 14 mm): the grains in a vertical slab "
             "through the pipe axis, coloured by their axial displacement since %s. Look for "
             "the soil moving with the pipe near the front face of the box and hardly at all near the far "
             "end, and for the motion turning upward near the front, more above the pipe than below it."
             % (snapshot_title(at_14), at_14["file"], since), "",
             "![soil displacement](plots/soil_displacement.png)", ""]
    if front is not None and rear is not None:
        lines += ["Mean axial displacement of the grains within 2 d50 of the pipe surface: %.2f mm over the "
                  "front quarter of the pipe, %.2f mm over the rear quarter." % (front * 1e3, rear * 1e3), ""]
    forces = summary["mean_contact_normal_force_near_pipe_front_quarter_N"]
    lines += ["Contact-force network (paper Figure 16, there seen from above): each line joins two touching "
              "grains, its width proportional to the normal force, in cross-sections near the front and at "
              "mid-length%s. Look for a homogeneous network around the pipe before the pull and stronger "
              "chains around the pipe near the front once the dense sand dilates (the paper's zone A)."
              % (", before the pull and at %s" % snapshot_title(at_14) if start else
                 " at %s (this run has no snapshot with contacts before the pull)" % snapshot_title(at_14)), "",
              "![contact network](plots/contact_network.png)", ""]
    if forces["pull_start"] is not None and forces["at_snapshot"] is not None:
        lines += ["Mean normal force of the contacts within 2 d50 of the pipe over its front quarter: %.1f N "
                  "before the pull, %.1f N at %s." % (forces["pull_start"], forces["at_snapshot"],
                                                       snapshot_title(at_14)), ""]
    band = shear_band.shear_band(start, at_14, u, pipe) if start is not None else None
    if band is not None:
        shear_band.plot_shear_band(band, os.path.join(plots, "shear_band.png"))
        summary["shear_band"] = band
        lines += ["Shear band (`tools/shear_band.py`): the grains' axial displacement since the pull start over "
                  "the pipe's own at their x (both less the bed's own motion), against their distance from the "
                  "pipe surface, over the %.2f m of pipe that moved at least a third of the leading end. The first "
                  "ring of grains follows %.1f %% of the pipe's motion; the soil's dragged motion falls to a quarter "
                  "of that %s from the surface (d50 = %.1f mm): the zone a zoned packing's fine shell must cover "
                  "(`[dem.shell] thickness`)." % (
                      band["pipe_length_counted_m"], 100.0 * (band["surface_follow_fraction"] or 0.0),
                      "%.0f mm (%.1f d50)" % (band["thickness_m"] * 1e3, band["thickness_m"] / band["d50_m"])
                      if band["thickness_m"] is not None else "beyond the profile",
                      band["d50_m"] * 1e3), "",
                  "![shear band](plots/shear_band.png)", ""]
    stress_lines, stresses = slab_stress_summary(results, at_14, series, plots)
    lines += stress_lines
    if stresses:
        summary["stress_along_box"] = stresses
    if all(s["has_network_grid"] for s in snapshots):
        lines += ["ParaView: open `snapshots/particles.xdmf`, a time series; per time a `particles` grid "
                  "(Glyph it with scale by `radius` and colour it by `displacement`, measured from the first "
                  "snapshot), a `contacts` grid of lines between touching grains with cell data "
                  "`normal_force` and `shear_force_magnitude` (a Tube filter scaled by `normal_force` draws "
                  "Figure 16) and an `interface` grid, the pipe surface. Snapshots:", ""]
    else:
        lines += ["ParaView: open `snapshots/particles.xdmf` (particles only: this run's snapshots predate "
                  "the contact and interface grids). Snapshots:", ""]
    lines += ["- `%s`: t = %.4f s, %s%s, %d contacts" % (
        s["file"], s["time"], s["reason"] or "no reason recorded",
        "" if math.isnan(s["leading_end_displacement"]) else ", leading end %.2f mm" % (s["leading_end_displacement"] * 1e3),
        len(s["normal_force"])) for s in snapshots]
    summary["snapshots"] = [{"file": s["file"], "time_s": s["time"], "reason": s["reason"],
                             "leading_end_displacement_m": None if math.isnan(s["leading_end_displacement"])
                             else s["leading_end_displacement"], "n_contacts": int(len(s["normal_force"]))}
                            for s in snapshots]
    return lines, summary


# ----------------------------------------------------------------- report

def peak_of(fe_summary):
    """The peak pull force, the leading-end displacement and strain there (the FE's)."""
    return {"force_N": fe_summary["peak_pull_force_N"], "displacement_m": fe_summary["leading_end_displacement_at_peak_m"],
            "strain": fe_summary["leading_end_strain_at_peak"]}


def load_comparison(results):
    """Another run's FE series and peak, labelled by its pipe material and pull speed."""
    series, _, run = load_run(results)
    label = "%s: %s" % (os.path.basename(os.path.normpath(results)), run.get("material", "unknown").split()[0])
    if "pull_speed" in run:
        label += ", %.4g m/s" % float(run["pull_speed"])
    return {"dir": results, "label": label, "series": series, "peak": peak_of(load_fe_summary(results))}


def dem_interface_series(results):
    """The DEM's dem_interface.csv as a structured array (columns by name);
    None without the file."""
    path = os.path.join(results, "dem_interface.csv")
    if not os.path.isfile(path):
        return None
    return np.genfromtxt(path, delimiter=",", names=True)


def pipe_normal_force(results, peak_time):
    """The sum of the grains' contact normal forces on the pipe (the DEM's
    dem_interface.csv, column normal_force_sum) when the pull starts (its
    leading end first moves), at the time of the peak pull force, and its
    largest over the pull: with Coulomb friction at the interface (eq. 5) the
    pull force is at most tan(friction angle) times it, so it tells a larger
    force from more friction or from more pressure. None without the file."""
    data = dem_interface_series(results)
    if data is None or data.size < 2 or "normal_force_sum" not in data.dtype.names:
        return None
    moving = np.nonzero(data["leading_end_displacement"] > 1e-7)[0]
    start = int(moving[0]) if moving.size else 0
    at_peak = int(np.argmin(np.abs(data["time"] - peak_time)))
    pulled = data["normal_force_sum"][start:]
    return {"pull_start": float(data["normal_force_sum"][start]), "at_peak": float(data["normal_force_sum"][at_peak]),
            "largest_during_pull": float(pulled.max()), "pull_start_time_s": float(data["time"][start]),
            "peak_time_s": float(data["time"][at_peak])}


def largest_overlap_ratio(results):
    """The largest grain-grain overlap over the smaller radius the DEM saw
    in the run (dem_interface.csv, column largest_overlap_ratio, its running
    largest at the neighbour rebuilds); None without the column. The linear
    law holds to a few per cent; the DEM warns past [dem.pull]
    overlap_warning (0.05 unless the case sets it) and stops past
    overlap_limit (0.1)."""
    data = dem_interface_series(results)
    if data is None or data.size < 1 or "largest_overlap_ratio" not in data.dtype.names:
        return None
    return float(np.max(np.atleast_1d(data["largest_overlap_ratio"])))


def case_of(results):
    """The case file the run wrote into its results folder (with its --set
    overrides), as a dict; {} when there is none."""
    import tomllib
    try:
        with open(os.path.join(results, "case.toml"), "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        return {}


def interface_inertial_number(case, run, pressures):
    """The inertial number of the pull at the pipe's surface, I = v sqrt(rho / p):
    GDR MiDi's I = gamma_dot d sqrt(rho / p) with the shear rate v / d of a
    wall sliding at v past grains of diameter d, so independent of d. p is the
    mean initial pressure on the pipe (Table 3's locations and zones), rho the
    grain density times the pull's density scaling if any. Below 1e-3 a
    granular flow is quasi-static, 1e-3 to 1e-1 the dense inertial regime;
    scaling the grains' density by f multiplies I by sqrt(f), as pulling
    sqrt(f) times faster does. None without the numbers."""
    values = [v for zone in (pressures or {}).values() for v in zone.values() if v and v > 0]
    speed = run.get("pull_speed")
    density = case.get("dem", {}).get("soil", {}).get("density", 2720.0)
    if not values or not speed:
        return None
    p = float(np.mean(values))
    return {"value": float(speed) * math.sqrt(density / p), "pull_speed_m_per_s": float(speed),
            "grain_density_kg_per_m3": density, "mean_initial_pressure_Pa": p,
            "definition": "v sqrt(rho / p): a wall sliding at v past grains at pressure p (GDR MiDi 2004); "
                          "quasi-static below 1e-3, dense inertial flow 1e-3 to 1e-1"}


def expected_error_of(results):
    """The case's [report.expected_error] (its error against a finer
    reference, from the last study); None when the case records none."""
    return case_of(results).get("report", {}).get("expected_error")


def expected_error_line(expected):
    """The report's sentence on how far to trust the numbers above."""
    if not expected:
        return ("Expected error: none recorded for this case (`[report.expected_error]`, from a study against "
                "a finer reference: README \"Studies\").")
    spread = expected.get("seed_spread")
    return ("Expected error against %s (%s%s): peak pull force %+.1f %%, leading-end strain at the peak "
            "%+.1f %%%s." % (
                expected["reference"], expected["source"],
                ", %s" % expected["measured"] if expected.get("measured") else "",
                100.0 * expected["peak_pull_force"], 100.0 * expected["leading_end_strain_at_peak"],
                "; one packing of this case scatters by %.0f %% about its mean, so read one run to that" % (
                    100.0 * spread) if spread else ""))


def write_report(results, case_name, wall_time, compare=()):
    series, profiles, run = load_run(results)
    fe = load_fe_summary(results)
    others = [load_comparison(d) for d in compare]
    plots = os.path.join(results, "plots")
    os.makedirs(plots, exist_ok=True)
    length = float(run["length"])
    peak = peak_of(fe)
    asce = fe["asce_eq15_force_per_length_N_per_m"]
    plot_force_displacement(series, os.path.join(plots, "force_displacement.png"), others)
    plot_strain(series, os.path.join(plots, "strain.png"), others)
    plot_force_per_length(series, length, asce, os.path.join(plots, "force_per_length.png"))
    summary = {"case": case_name}
    summary.update({k: fe[k] for k in ("peak_pull_force_N", "leading_end_displacement_at_peak_m",
                                       "leading_end_strain_at_peak", "peak_force_per_length_N_per_m",
                                       "asce_eq15_force_per_length_N_per_m", "asce_eq15_inputs",
                                       "final_leading_end_displacement_m")})
    summary.update({"wall_time_s": wall_time, "pipe_material": run.get("material", "unknown")})
    if "largest_kinetic_to_internal_energy_ratio" in run:  # the quasi-static check (fe.mass_scaling)
        summary["pipe_quasi_static"] = {
            "mass_scaling": float(run.get("mass_scaling", 1.0)),
            "largest_kinetic_to_internal_energy_ratio": float(run["largest_kinetic_to_internal_energy_ratio"]),
            "at_time_s": float(run.get("largest_kinetic_to_internal_energy_ratio_time", float("nan"))),
            "threshold": float(run.get("quasi_static_energy_ratio", float("nan")))}  # RunRecorder's
    if others:
        summary["compared"] = [{"results": o["dir"], "label": o["label"], "peak_pull_force_N": o["peak"]["force_N"],
                                "leading_end_displacement_at_peak_m": o["peak"]["displacement_m"],
                                "leading_end_strain_at_peak": o["peak"]["strain"],
                                "peak_force_change": o["peak"]["force_N"] / peak["force_N"] - 1.0} for o in others]
    # null in the FE's JSON: no node of the pipe in that zone (a short pipe)
    pressures = {zone: {loc: float("nan") if p is None else p for loc, p in values.items()}
                 for zone, values in fe.get("initial_pressures_Pa", {}).items()}
    if pressures:
        plot_pressures(pressures, os.path.join(plots, "initial_pressures.png"))
        summary["initial_pressures_Pa"] = fe["initial_pressures_Pa"]
    front_mid = fe.get("front_to_mid_strain")
    if front_mid:
        summary["front_to_mid_strain"] = front_mid
    if profiles:
        plot_profiles(profiles, os.path.join(plots, "profiles.png"))
        # the profile of the FE's front/mid ratio, nearest 14 mm
        drawn = [p for p in profiles if front_mid and p["label"] == front_mid["profile"]] or profiles[-1:]
        plot_transverse(drawn[0], os.path.join(plots, "transverse.png"))
    soil_lines, soil = write_soil_figures(results, run, plots, series)
    if soil:
        summary["soil"] = soil
    normal = pipe_normal_force(results, fe["time_at_peak_s"])
    if normal:
        summary["normal_force_on_pipe_N"] = normal
    expected = expected_error_of(results)
    summary["expected_error"] = expected
    inertial = interface_inertial_number(case_of(results), run, pressures)
    if inertial:
        summary["interface_inertial_number"] = inertial
    overlap = largest_overlap_ratio(results)
    if overlap is not None:
        summary["largest_overlap_ratio"] = overlap
    balance = energy_balance.coupled_energy_balance(results)
    if balance:
        summary["energy_balance"] = balance
    with open(os.path.join(results, "summary.json"), "w") as fh:
        json.dump(summary, fh, indent=2)

    def pct(ours, ref):
        return "%+.0f %%" % (100.0 * (ours / ref - 1.0)) if ref else "-"

    lines = ["# Pull-out report: %s" % case_name, "",
             "Pipe material: %s. Wall time %.0f s." % (summary["pipe_material"], wall_time or float("nan")), "",
             "| quantity | paper (FE-DE) | measured | fdcosim | vs measured |", "|---|---|---|---|---|",
             "| peak pull-out force (kN) | %.2f | %.2f | %.2f | %s |" % (
                 paper.PAPER_PEAK_FORCE_N / 1e3, paper.MEASURED_PEAK_FORCE_N / 1e3, peak["force_N"] / 1e3,
                 pct(peak["force_N"], paper.MEASURED_PEAK_FORCE_N)),
             "| leading-end displacement at peak (mm) | %.1f | %.1f | %.1f | |" % (
                 paper.PAPER_PEAK_DISPLACEMENT_M * 1e3, paper.MEASURED_PEAK_DISPLACEMENT_M * 1e3,
                 peak["displacement_m"] * 1e3),
             "| leading-end strain at peak (µε) | %.0f | %.0f | %.0f | %s |" % (
                 paper.PAPER_PEAK_STRAIN * 1e6, paper.MEASURED_PEAK_STRAIN * 1e6, peak["strain"] * 1e6,
                 pct(peak["strain"], paper.MEASURED_PEAK_STRAIN)),
             "| peak force per length (kN/m) | %.2f | | %.2f | ASCE eq. 15: %.2f |" % (
                 paper.PAPER_PEAK_FORCE_PER_LENGTH / 1e3, peak["force_N"] / length / 1e3, asce / 1e3)]
    if front_mid:
        lines.append("| front/mid strain ratio at %.0f mm | %.1f | | %.1f | |" % (
            front_mid["at_leading_displacement_m"] * 1e3,
            paper.PAPER_FRONT_STRAIN_14MM / paper.PAPER_MID_STRAIN_14MM,
            float("nan") if front_mid["ratio"] is None else front_mid["ratio"]))
    lines += ["", expected_error_line(expected)]
    if normal:
        lines += ["", "Normal force of the grains on the pipe (the sum over its contacts): %.2f kN when the pull "
                  "starts, %.2f kN at the peak (largest %.2f kN); the peak pull force is %.2f times it, against "
                  "tan(interface friction) at full slip (eq. 5)." % (
                      normal["pull_start"] / 1e3, normal["at_peak"] / 1e3, normal["largest_during_pull"] / 1e3,
                      peak["force_N"] / normal["at_peak"] if normal["at_peak"] else float("nan"))]
    if inertial:
        lines += ["", "Inertial number of the pull at the pipe's surface, v √(ρ/p) = %.2g (v = %.3g m/s, p = %.1f "
                  "kPa the mean initial pressure): %s (GDR MiDi: quasi-static below 1e-3; a faster pull or heavier "
                  "grains raise it)." % (inertial["value"], inertial["pull_speed_m_per_s"],
                                         inertial["mean_initial_pressure_Pa"] / 1e3,
                                         "quasi-static" if inertial["value"] < 1e-3 else "the dense inertial regime"
                                         if inertial["value"] < 0.1 else "a rapid flow")]
    if overlap is not None:
        # the DEM's own warning level ([dem.pull] overlap_warning, box_scenes.hpp's default)
        warning = case_of(results).get("dem", {}).get("pull", {}).get("overlap_warning", 0.05)
        lines += ["", "Largest grain overlap in the run: %.2g of the smaller radius%s." % (
            overlap, "" if not warning or overlap <= warning else
            " (**past the warning level %g**: the linear contact law is stretched; stiffer grains or a lighter "
            "load)" % warning)]
    if balance:
        lines += ["", energy_balance.balance_line(balance)]
    if "pipe_quasi_static" in summary:
        q = summary["pipe_quasi_static"]
        lines += ["", "Pipe inertia: mass scaling %g; the kinetic energy of the pipe reached at most %.2g %% of its "
                  "internal energy once a tenth of the pull was applied (t = %.3f s)%s." % (
                      q["mass_scaling"], 100.0 * q["largest_kinetic_to_internal_energy_ratio"], q["at_time_s"],
                      "" if q["largest_kinetic_to_internal_energy_ratio"] <= q["threshold"] or q["mass_scaling"] == 1
                      else ": **above %.0f %%, the scaled run is not quasi-static**" % (100.0 * q["threshold"]))]
    lines += ["", "![force-displacement](plots/force_displacement.png)", "![strain](plots/strain.png)",
              "![force per length](plots/force_per_length.png)"]
    if pressures:
        lines += ["", "## Initial pressures (kPa), Table 3", "",
                  "| location | Hoeg | " + " | ".join("paper %s | fdcosim %s" % (z, z) for z in paper.ZONES) + " |",
                  "|---|---|" + "---|---|" * len(paper.ZONES)]
        for loc in paper.LOCATIONS:
            cells = []
            for k, zone in enumerate(paper.ZONES):
                cells.append("%.2f | %.2f" % (paper.PAPER_ZONES_PA[loc][k] / 1e3, pressures[zone][loc] / 1e3))
            lines.append("| %s | %.2f | %s |" % (loc, paper.HOEG_PA[loc] / 1e3, " | ".join(cells)))
        lines += ["", "Against Hoeg's solution, within the paper's own ±15 %, per zone:", "",
                  "| location | Hoeg | " + " | ".join("fdcosim %s" % z for z in paper.ZONES) + " | within ±15 % |",
                  "|---|---|" + "---|" * len(paper.ZONES) + "---|"]
        for loc in paper.LOCATIONS:
            hoeg = paper.HOEG_PA[loc]
            devs = [pressures[zone][loc] / hoeg - 1.0 for zone in paper.ZONES]
            lines.append("| %s | %.2f | %s | %d of %d zones |" % (
                loc, hoeg / 1e3, " | ".join("%+.0f %%" % (100 * d) for d in devs),
                sum(abs(d) <= 0.15 for d in devs), len(devs)))
        lines += ["", "![pressures](plots/initial_pressures.png)"]
    if profiles:
        lines += ["", "## Along the pipe (Figures 11-13)", "", "![profiles](plots/profiles.png)",
                  "![transverse](plots/transverse.png)"]
    if others:
        lines += ["", "## Compared runs", "", "| run | peak force (kN) | at (mm) | strain at peak (µε) | vs this run |",
                  "|---|---|---|---|---|"]
        lines += ["| %s | %.2f | %.1f | %.0f | %s |" % (o["label"], o["peak"]["force_N"] / 1e3,
                                                      o["peak"]["displacement_m"] * 1e3, o["peak"]["strain"] * 1e6,
                                                      pct(o["peak"]["force_N"], peak["force_N"])) for o in others]
        lines += ["", "Their curves are drawn dashed on the force and strain plots."]
    lines += soil_lines
    with open(os.path.join(results, "report.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return summary


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results")
    parser.add_argument("--case-name", default=None)
    parser.add_argument("--wall-time", type=float, default=None)
    parser.add_argument("--compare", action="append", default=[], metavar="DIR",
                        help="another run's results folder to draw beside this one (repeatable)")
    args = parser.parse_args()
    for other in args.compare:
        if not os.path.exists(os.path.join(other, "fe.h5")):
            parser.error("--compare %s: no fe.h5 there (expected the results folder of a pull-out run)" % other)
    summary = write_report(args.results, args.case_name or os.path.basename(os.path.normpath(args.results)),
                           args.wall_time, args.compare)
    print("report: peak %.0f N at %.1f mm, strain %.0f µε -> %s" % (
        summary["peak_pull_force_N"], summary["leading_end_displacement_at_peak_m"] * 1e3,
        summary["leading_end_strain_at_peak"] * 1e6, os.path.join(args.results, "report.md")))


if __name__ == "__main__":
    main()
