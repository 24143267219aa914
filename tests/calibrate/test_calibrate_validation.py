#!/usr/bin/env python3
"""`fdcosim calibrate` on a pull-out refuses bad input before anything runs
(README "Calibrating the interface friction"): each error names the option,
its value and what was expected, exits 1 and says nothing was run; no
output folder and no stage cache are made, no run is started. The key and
the bounds are checked against the case itself with `fdcosim check`
(a misspelt key, an angle the case's reader does not take).

It also checks the dispatch: a triaxial case still goes to
fdcosim-calibrate (its own usage, or, where it is not built, the launcher's
"cannot start .../fdcosim-calibrate"), and the script refuses a case that
is not a pull-out when started directly.

No tolerance: these are messages and folders, checked exactly.

usage: test_calibrate_validation.py BIN_DIR PULLOUT_CASE TRIAXIAL_CASE TOOLS_DIR WORK_DIR
"""
import os
import shutil
import subprocess
import sys

failures = []


def check(condition, message):
    print(("ok   " if condition else "FAIL ") + message, flush=True)
    if not condition:
        failures.append(message)


def main():
    bin_dir, case, triaxial, tools, work = sys.argv[1:6]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    out, cache = os.path.join(work, "out"), os.path.join(work, "cache")
    launcher = os.path.join(bin_dir, "fdcosim")

    def calibrate(*options):
        command = [launcher, "calibrate", case, "--out", out, "--stage-cache", cache, *options]
        result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60)
        print("  $ " + " ".join(options) + "\n" + "".join("  | " + l + "\n" for l in
                                                         (result.stdout + result.stderr).splitlines()))
        return result

    bad = [
        (["--target-peak-force", "0"], "--target-peak-force 0: expected a peak pull force in N > 0"),
        (["--target-peak-force", "-6800"], "--target-peak-force -6800: expected a peak pull force in N > 0"),
        (["--target-peak-force", "lots"], "--target-peak-force lots: expected a peak pull force in N > 0"),
        (["--target-peak-force", "3000", "--bounds", "0,45"],
         "--bounds 0,45: expected LOWER,UPPER in degrees with 0 < LOWER < UPPER < 90"),
        (["--target-peak-force", "3000", "--bounds", "15,90"],
         "--bounds 15,90: expected LOWER,UPPER in degrees with 0 < LOWER < UPPER < 90"),
        (["--target-peak-force", "3000", "--bounds", "45,15"],
         "--bounds 45,15: expected LOWER,UPPER in degrees with 0 < LOWER < UPPER < 90"),
        (["--target-peak-force", "3000", "--bounds", "30"],
         "--bounds 30: expected LOWER,UPPER in degrees with 0 < LOWER < UPPER < 90"),
        (["--target-peak-force", "3000", "--tolerance", "0"],
         "--tolerance 0: expected a relative miss of the peak force in (0, 1)"),
        (["--target-peak-force", "3000", "--max-runs", "0"], "--max-runs 0: expected a whole number of runs >= 1"),
        (["--target-peak-force", "3000", "--key", "dem.interface.friction_angl"],
         "--key dem.interface.friction_angl: expected a key of the case %s: unknown key "
         "dem.interface.friction_angl = 15.0: not a key of [dem.interface]" % os.path.abspath(case)),
        (["--target-peak-force", "3000", "--key", "dem.scene"],
         "--key dem.scene: expected a key holding an angle in degrees (the case has dem.scene = \"pullout\")"),
        (["--target-peak-force", "3000", "--bounds", "15,89.5"],
         "--bounds 15,89.5: expected angles the case takes for dem.interface.friction_angle: "
         "dem.interface.friction_angle = 89.5: expected a number in [0, 89]"),
        (["--target-peak-force", "3000", "--set", "fe.pull.sped=0.01"],
         "--set fe.pull.sped=0.01: expected an override the case takes: unknown key fe.pull.sped = 0.01"),
        (["--target-peak-force", "3000", "--set", "nonsense"], "--set nonsense: expected KEY=VALUE"),
    ]
    for options, message in bad:
        r = calibrate(*options)
        label = " ".join(options)
        check(r.returncode == 1, "%s: exit 1 (got %d)" % (label, r.returncode))
        check(("fdcosim calibrate: error: " + message) in r.stderr, "%s: the error says: %s" % (label, message))
        check("nothing was run" in r.stderr and "running" not in r.stdout, "%s: it says nothing was run" % label)
        check(not os.path.exists(out) and not os.path.exists(cache), "%s: no output folder, no stage cache" % label)

    # The dispatch by scene.
    r = subprocess.run([launcher, "calibrate", triaxial, "--help"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True, timeout=60)
    if os.path.exists(os.path.join(bin_dir, "fdcosim-calibrate")):
        check(r.returncode == 0 and "usage: fdcosim-calibrate CASE --targets" in r.stdout,
              "a triaxial case goes to fdcosim-calibrate (its usage)")
    else:
        check("cannot start %s" % os.path.join(bin_dir, "fdcosim-calibrate") in r.stderr,
              "a triaxial case goes to fdcosim-calibrate (not built here: cannot start it)")
    r = subprocess.run([launcher, "calibrate", case, "--help"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True, timeout=60)
    check(r.returncode == 0 and "--target-peak-force" in r.stdout and "Illinois" in r.stdout,
          "a pull-out case goes to the interface calibration (its usage)")
    r = subprocess.run([launcher, "calibrate", "--help"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                       timeout=60)
    check('"pullout"' in r.stdout and '"triaxial"' in r.stdout, "fdcosim calibrate --help names both")
    r = subprocess.run([sys.executable, os.path.join(tools, "calibrate_interface.py"), triaxial,
                        "--target-peak-force", "3000", "--fdcosim", launcher, "--out", out],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60)
    print(r.stderr)
    check(r.returncode == 1 and 'expected a pull-out case ([dem] scene = "pullout"), not [dem] scene = "triaxial"'
          in r.stderr and not os.path.exists(out), "the script refuses a triaxial case, nothing run")

    print("%d failure(s)" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
