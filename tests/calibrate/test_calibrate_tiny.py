#!/usr/bin/env python3
"""`fdcosim calibrate` end to end on the tiny pull-out
(tests/end_to_end/pullout_tiny.toml, a few seconds a run), through the real
launcher, coupler and solvers, as README "Calibrating the interface
friction" says it works:

1. a first invocation with --max-runs 1 measures the peak F0 at the case's
   angle (40 degrees) and stops (exit 2, no match);
2. the calibration to 1.1 x F0 (a target taken from that run, so that no
   measured number is written here) reuses that run (resume: "done before
   with the same inputs, not rerun"), converges in 2 to 4 runs in all,
   with the matched run's peak (read back from its summary.json) within
   the tolerance of the target, at an angle above 40 degrees (a higher
   target needs more friction); it prints the table as it goes, the
   matched angle, the --set line and the comment for the case, and writes
   calibration.md and calibration.json;
3. the same command again runs nothing and gives the same angle.

The packing: the tiny case keys it on [dem.interface] as the pull-out cases
do, so each new angle would make its own packing, a different one, and the
peak would scatter by several per cent between angles 0.2 degree apart
(seen once: 2883 N at 40.98, 2759 N at 40.79), more than the 3 % asked here.
This test overrides the stage's keyed_on without dem.interface, so every
run reuses the packing of the first (checked from the records) and the peak
is a smooth function of the angle: the test is of the search and its
records, not of the grains' scatter. Tolerance 3 %: the run-to-run change
of the peak on one packing is well under that.

usage: test_calibrate_tiny.py BIN_DIR CASE_TOML WORK_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import time

failures = []
TOLERANCE = 0.03
SHARED_PACKING = 'stages.packing.keyed_on=["dem.soil", "dem.walls", "dem.box", "dem.pipe", "dem.packing"]'


def check(condition, message):
    print(("ok   " if condition else "FAIL ") + message, flush=True)
    if not condition:
        failures.append(message)


def main():
    bin_dir, case, work = (os.path.abspath(a) for a in sys.argv[1:4])
    shutil.rmtree(work, ignore_errors=True)
    out, cache = (os.path.join(work, name) for name in ("out", "cache"))  # both made by the runs
    base = [os.path.join(bin_dir, "fdcosim"), "calibrate", case, "--set", "coupling.trace=false",
            "--set", SHARED_PACKING, "--tolerance", str(TOLERANCE), "--max-runs", "4", "--out", out,
            "--stage-cache", cache]

    def calibrate(*options):
        begin = time.monotonic()
        r = subprocess.run(base + list(options), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=300)
        print("".join("  | " + l + "\n" for l in r.stdout.splitlines() if not l.startswith("[")), flush=True)
        print("  (%.0f s)" % (time.monotonic() - begin))
        with open(os.path.join(out, "calibration.json")) as fh:
            return r, json.load(fh)

    # 1. the peak at the case's angle
    r, first = calibrate("--target-peak-force", "1", "--max-runs", "1")
    check(r.returncode == 2 and first["status"] == "max_runs", "the one-run invocation stops without a match (exit 2)")
    check(len(first["rows"]) == 1 and first["rows"][0]["angle"] == 40.0, "its run is at the case's 40 degrees")
    f0 = first["rows"][0]["headline"]["peak_pull_force_N"]
    target = float("%.1f" % (1.1 * f0))
    print("peak at 40 degrees: %.1f N; target %.1f N" % (f0, target))

    # 2. the calibration, resuming from that run
    r, result = calibrate("--target-peak-force", "%.1f" % target)
    text = r.stdout
    check(r.returncode == 0 and result["status"] == "converged", "the calibration converges (exit %d, %s)" % (
        r.returncode, result["status"]))
    rows = result["rows"]
    check(2 <= len(rows) <= 4, "in 2 to 4 runs (%d)" % len(rows))
    check("[1/≤4] friction_angle=40.000: done before with the same inputs, not rerun" in text and not rows[0]["ran"],
          "the first run is reused from the earlier invocation, not redone")
    check(all(row["ran"] for row in rows[1:]), "the other runs are made now")
    matched = result["matched_angle"]
    folder = [row["folder"] for row in rows if row["angle"] == matched][0]
    with open(os.path.join(folder, "summary.json")) as fh:
        peak = json.load(fh)["peak_pull_force_N"]
    check(abs(peak / target - 1) <= TOLERANCE, "the matched run's peak %.1f N is within %g %% of %.1f N" % (
        peak, 100 * TOLERANCE, target))
    check(matched > 40.0, "the angle rose for a higher target (%.3f degrees)" % matched)
    check(all(15.0 <= row["angle"] <= 45.0 for row in rows), "every angle is inside the default bounds 15,45")
    records = []
    for row in rows:
        with open(os.path.join(row["folder"], "study-run.json")) as fh:
            records.append(json.load(fh))
    check(records[0]["stages"]["packing"]["status"] == "made" and
          all(rec["stages"]["packing"]["status"] == "reused" and
              rec["stages"]["packing"]["key"] == records[0]["stages"]["packing"]["key"] for rec in records[1:]),
          "the packing is made once and reused by every later run (stage cache)")
    check(all(rec["arguments"][-1] == "dem.interface.friction_angle=%r" % row["angle"]
              for rec, row in zip(records, rows)), "each run has --set dem.interface.friction_angle=ANGLE")
    header = "run  angle (deg)  chosen by"
    check(sum(line.startswith(header) for line in text.splitlines()) == 2,
          "the table's header is printed as it goes and with the final table")
    check("use: --set coupling.trace=false --set '%s' --set dem.interface.friction_angle=%r" % (
        SHARED_PACKING, matched) in text, "the --set line to use is printed")
    check("#   fdcosim calibrate %s" % case in text and "# matched: dem.interface.friction_angle" in text,
          "the comment to paste (command, table, match) is printed")
    md = open(os.path.join(out, "calibration.md")).read()
    check("| run | angle (deg) | chosen by | peak (N) | at (mm) | strain at peak (µε) | wall (s) | error |" in md and
          "Use it with:" in md and "```toml" in md, "calibration.md has the table, the --set line and the comment")
    check(result["rows"][-1]["headline"]["leading_end_strain_at_peak"] is not None, "the strain at the peak is recorded")

    # 3. the same command again runs nothing
    r, again = calibrate("--target-peak-force", "%.1f" % target)
    check(r.returncode == 0 and again["matched_angle"] == matched, "the rerun matches the same angle")
    check("running" not in r.stdout and r.stdout.count("done before with the same inputs, not rerun") == len(rows),
          "the rerun runs nothing")

    print("%d failure(s)" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
