#!/usr/bin/env python3
"""End-to-end test of the coupled pull-out: a reduced
pull-out (tests/end_to_end/pullout_tiny.toml) through the launcher, the
coupler, the FE and the DEM process, checked against physical invariants:

1. action = reaction at every exchange: the total force the DEM returns on
   the interface triangles equals the total nodal force the FE receives,
   step by step (the eq. 12 transpose conserves the sum exactly; tolerance:
   round-off, 1e-9 of the force scale).
2. The reaction at the leading end balances the total axial soil force on
   the pipe during the pull, within the dynamic-relaxation residual: the
   mass-proportional damping drag c m v (c from the run, m the pipe's mass,
   v the pull speed, an upper bound of the mean pipe velocity) plus 5 % of
   the force scale for the sampling offset between the two solvers' series.
3. The surcharge is held: the top-wall stress averaged over the second half
   of the hold before the pull is within 2 % of 5.6 kPa (the servo's accuracy
   at equilibrium, tests/dem/test_servo_wall).
4. The run is repeatable: a second run (reusing the cached packing stage, and
   saying so) gives bitwise the same pull-force series at the same thread
   count.
5. The soil snapshots of paper Figures 15-16 exist: one when the pull starts
   and one at the listed leading-end displacement (reached within one step
   of the pull), each holding contacts whose Polyline connectivity joins
   touching spheres; the XDMF is well-formed XML and gives those frames a
   contacts grid; the report script draws both soil figures from them.
6. The pipe rests on the soil before the pull: the net transverse soil
   force on it stays within 2 % of the grains' normal force on it, and it
   keeps at least 90 % of its contacts (the damping that stops it ringing).
7. The report's --compare draws another run beside this one: the identical
   rerun compares at exactly 0 % difference of the peak force.
8. The DEM's soil stress along the box (dem_summary.json, in the report) holds the
   vertical equilibrium before the pull: the mean sigma_zz of the slabs is
   within 30 % of the surcharge plus half the soil's weight per area.
9. The coupled energy balance closes (tools/energy_balance.py): the work of
   the pull, of gravity and of the walls equals what the pipe and the soil
   hold and dissipated within 1 % of the energy in play (the work put in
   and the energy held at the start). Each solver's ledger
   closes to its time discretisation and the serial coupling's interface
   work cancels to its own; measured 0.04 %, so 1 % leaves a margin of 25,
   and any term left out or counted twice (the pipe's damping is 10 % of the
   pull's work, the soil's friction 39 %) is far beyond it.

usage: test_pullout_end_to_end.py BIN_DIR CASE_TOML WORK_DIR
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tomllib

import h5py
import numpy as np

SURCHARGE = 5.6e3
failures = []
passes = []


def check(condition, message):
    print(("ok   " if condition else "FAIL ") + message)
    (passes if condition else failures).append(message)


def run(bin_dir, case, out, cache):
    command = [os.path.join(bin_dir, "fdcosim"), "run", case, "--out", out, "--stage-cache", cache]
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=900)
    print(result.stdout[-3000:])
    if result.returncode != 0:
        print("FAIL fdcosim run exited %d" % result.returncode)
        sys.exit(1)
    return result.stdout


def read_dem_series(out):
    with open(os.path.join(out, "dem_interface.csv")) as fh:
        rows = [r for r in csv.DictReader(fh)]
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


SNAPSHOT_AT = 0.002  # m, [dem.output] snapshots_at of pullout_tiny.toml


def check_snapshots(out, pull_speed, t_fe, dem):
    import glob
    import xml.etree.ElementTree as ElementTree
    snapshots = {}
    for path in sorted(glob.glob(os.path.join(out, "snapshots", "particles_*.h5"))):
        with h5py.File(path, "r") as h5:
            reason = h5["particles"].attrs.get("reason", b"")
            reason = reason.decode() if isinstance(reason, bytes) else str(reason)
            position = h5["particles/position"][()]
            radius = h5["particles/radius"][()]
            slots = h5["contacts/slots"][()].astype(int)
            overlap = h5["contacts/overlap"][()]
            gap = np.linalg.norm(position[slots[:, 0]] - position[slots[:, 1]], axis=1) - \
                (radius[slots[:, 0]] + radius[slots[:, 1]] - overlap)
            snapshots[reason] = {"n_contacts": len(overlap), "worst_gap": np.abs(gap).max() if len(gap) else 0.0,
                                 "leading": float(h5["particles"].attrs.get("leading_end_displacement", np.nan))}
    print("info snapshots: %s" % ", ".join("%s (%d contacts)" % (r, s["n_contacts"]) for r, s in snapshots.items()))
    for wanted in ("first_step", "pull_start", "displacement %g m" % SNAPSHOT_AT, "end"):
        found = [s for r, s in snapshots.items() if wanted in r]
        check(len(found) == 1 and found[0]["n_contacts"] > 0, "a snapshot '%s' with contacts" % wanted)
        if found:
            check(found[0]["worst_gap"] <= 1e-12, "its Polyline joins touching spheres: distance = r1 + r2 - "
                  "overlap (worst difference %.1g m)" % found[0]["worst_gap"])
    at = [s for r, s in snapshots.items() if "displacement" in r]
    step = pull_speed * np.diff(t_fe).max()
    if at:
        check(SNAPSHOT_AT <= at[0]["leading"] <= SNAPSHOT_AT + step,
              "the %g m snapshot is taken at a leading-end displacement of %.5f m" % (SNAPSHOT_AT, at[0]["leading"]))
    xdmf = ElementTree.parse(os.path.join(out, "snapshots", "particles.xdmf"))
    contact_grids = [g for g in xdmf.iter("Grid") if g.get("Name") == "contacts"]
    check(len(contact_grids) == len(snapshots), "the XDMF parses and has a contacts grid for each of the %d frames"
          % len(snapshots))
    report = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "pullout_report.py")
    result = subprocess.run([sys.executable, report, out], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, timeout=300)
    print(result.stdout[-2000:])
    check(result.returncode == 0 and all(os.path.exists(os.path.join(out, "plots", name))
                                         for name in ("soil_displacement.png", "contact_network.png",
                                                      "soil_stress_along_box.png")),
          "the report draws the soil displacement field, the contact network and the soil stress along the box")
    with open(os.path.join(out, "summary.json")) as fh:
        stresses = json.load(fh).get("soil", {}).get("stress_along_box", {})
    before = stresses.get("before_pull")
    if before:
        # Vertical equilibrium of the frictionless box at rest: the depth mean
        # of sigma_zz is the surcharge plus half the soil's weight per area.
        # The slab sums miss the floor's and the top's contacts (one grain
        # radius of branch each: 2 x 20 mm of the 0.3 m height, 13 %) and the
        # pipe's, which carry the soil above it (its 0.11 m of the 0.3 m width
        # over the pipe's 0.11 m height; the pipe has 12 % of the section).
        height = dem["box"]["size"][2]
        expected = SURCHARGE + 0.5 * (1.0 - dem["packing"]["porosity"]) * dem["soil"]["density"] * 9.81 * height
        mean_zz = float(np.mean(before["zz"]))
        check(abs(mean_zz / expected - 1.0) < 0.3,
              "the soil's mean vertical stress before the pull, %.2f kPa, is within 30 %% of surcharge + half the "
              "weight, %.2f kPa" % (mean_zz / 1e3, expected / 1e3))
    else:
        check(False, "the report gives the soil stress along the box before the pull")


def main():
    bin_dir, case, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    cache = os.path.join(work, "cache")
    first = os.path.join(work, "first")
    second = os.path.join(work, "second")
    log1 = run(bin_dir, case, first, cache)
    check("stage packing: running" in log1, "the first run makes the packing stage")
    check(os.path.exists(os.path.join(first, "summary.json")) and os.path.exists(os.path.join(first, "report.md")),
          "the launcher wrote the report after the run (summary.json, report.md)")

    # 1. action = reaction at every exchange (trace.h5).
    with h5py.File(os.path.join(first, "trace.h5"), "r") as trace:
        dem = trace["dem/forces/values"][()].reshape(len(trace["dem/forces/step"]), -1, 3).sum(axis=1)
        fe = trace["fe/forces/values"][()].reshape(len(trace["fe/forces/step"]), -1, 3).sum(axis=1)
        dem_steps = trace["dem/forces/step"][()]
        fe_steps = trace["fe/forces/step"][()]
    common = np.intersect1d(dem_steps, fe_steps)
    check(len(common) > 10, "the trace holds %d exchanges" % len(common))
    d = dem[np.searchsorted(dem_steps, common)]
    f = fe[np.searchsorted(fe_steps, common)]
    scale = max(np.abs(d).max(), 1.0)
    worst = np.abs(d - f).max()
    check(worst <= 1e-9 * scale, "DEM force sum = FE force sum at every exchange (worst %.3g N of %.3g N)"
          % (worst, scale))

    # 2. leading-end reaction against the total axial soil force on the pipe.
    with h5py.File(os.path.join(first, "fe.h5"), "r") as h5:
        t_fe = h5["series/time"][()]
        pull = h5["series/pull_force"][()]
        disp = h5["series/leading_end_displacement"][()]
        run_attrs = dict(h5["run"].attrs)
    dem_series = read_dem_series(first)
    soil_x = np.interp(t_fe, dem_series["time"], dem_series["force_x"])
    pulling = disp > 0.5 * disp.max()
    check(pulling.sum() >= 5, "%d FE samples in the second half of the pull" % pulling.sum())
    c = float(run_attrs["damping_coefficient"])
    area = math.pi / 4 * (float(run_attrs["outside_diameter"]) ** 2 -
                          (float(run_attrs["outside_diameter"]) - 2 * float(run_attrs["wall_thickness"])) ** 2)
    mass = float(run_attrs["density"]) * area * float(run_attrs["length"])
    speed = 0.15
    force_scale = np.abs(pull[pulling]).mean()
    bound = c * mass * speed + 0.05 * force_scale
    # The soil force on the pipe (on the triangles) opposes the pull.
    imbalance = np.abs((pull[pulling] + soil_x[pulling]).mean())
    check(force_scale > 1.0, "the pipe is loaded (mean pull force %.1f N)" % force_scale)
    check(imbalance <= bound, "pull force %.1f N balances the soil's axial force %.1f N (|sum| %.1f N <= %.1f N)"
          % (pull[pulling].mean(), soil_x[pulling].mean(), imbalance, bound))

    # 3. the surcharge is held while the soil settles on the deformable pipe
    # (second half of the hold before the pull, the state Table 3's pressures
    # are taken from). During the pull the dilating soil outruns the servo in
    # this 7-grain box; that stress is printed, not asserted.
    top = dem_series["top_stress"]
    t_dem = dem_series["time"]
    hold_end = t_fe[disp > 0][0] if (disp > 0).any() else t_fe[-1]
    settled = (t_dem > 0.5 * hold_end) & (t_dem < hold_end)
    check(settled.sum() >= 3, "%d DEM samples in the second half of the hold" % settled.sum())
    mean_top = top[settled].mean()
    check(abs(mean_top - SURCHARGE) <= 0.02 * SURCHARGE,
          "top-wall stress %.0f Pa before the pull (target %.0f Pa +- 2 %%, the servo's equilibrium accuracy)"
          % (mean_top, SURCHARGE))
    print("info top-wall stress during the second half of the pull: %.0f Pa" % top[t_dem > t_fe[pulling][0]].mean())

    # 6. the pipe rests on the soil before the pull: without self-weight the
    # net transverse soil force on a pipe at rest is zero; 2 % of the grains'
    # normal force on it is the margin (a pipe ringing against the grains,
    # as without [fe.damping] local, swung by 30 % of it and lost two thirds
    # of its contacts), and its contacts are kept (at least 90 % of those at
    # the start of the hold, when the packing had settled on the rigid pipe).
    transverse = np.hypot(dem_series["force_y"], dem_series["force_z"])[settled]
    normal = dem_series["normal_force_sum"][settled]
    check(normal.min() > 0.0 and (transverse / normal).max() <= 0.02,
          "net transverse force on the pipe in the hold at most %.2g %% of the normal force %.0f N (limit 2 %%)"
          % (100.0 * (transverse / normal).max(), normal.mean()))
    contacts = dem_series["n_contacts"]
    check(contacts[settled].min() >= 0.9 * contacts[0],
          "the pipe keeps its contacts through the hold (%d at least, %d at the start)"
          % (contacts[settled].min(), contacts[0]))

    # 4. repeatable, the cached stage reused.
    log2 = run(bin_dir, case, second, cache)
    check("stage packing: reusing" in log2, "the second run reuses the saved packing stage")
    with h5py.File(os.path.join(second, "fe.h5"), "r") as h5:
        pull2 = h5["series/pull_force"][()]
    check(pull2.shape == pull.shape and np.array_equal(pull2, pull), "the rerun gives the same pull-force series")

    # 5. the snapshots of Figures 15-16, and the report's figures from them.
    with open(case, "rb") as fh:
        dem_section = tomllib.load(fh)["dem"]
    check_snapshots(first, speed, t_fe, dem_section)

    # 7. the report compares runs: the identical rerun differs by exactly 0 %.
    report = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "pullout_report.py")
    result = subprocess.run([sys.executable, report, first, "--compare", second], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, timeout=300)
    with open(os.path.join(first, "summary.json")) as fh:
        compared = json.load(fh).get("compared", [])
    with open(os.path.join(first, "report.md")) as fh:
        has_section = "## Compared runs" in fh.read()
    check(result.returncode == 0 and len(compared) == 1 and compared[0]["peak_force_change"] == 0.0 and has_section,
          "report --compare with the rerun: one compared run, peak force change exactly 0")

    # 9. the coupled energy balance in summary.json.
    with open(os.path.join(first, "summary.json")) as fh:
        balance = json.load(fh).get("energy_balance")
    check(balance is not None and abs(balance["relative_residual"]) <= 0.01 and balance["work_in_J"]["pull"] > 0.0,
          "coupled energy balance closes within 1 %% of the energy in play: %s" % (
              "%.3g %% (FE %.2g J, DEM %.2g J, interface %.2g J)" % (
                  100.0 * balance["relative_residual"], balance["fe_residual_J"], balance["dem_residual_J"],
                  balance["interface_mismatch_J"]) if balance else "missing"))

    print("%d passed, %d failed" % (len(passes), len(failures)))
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
