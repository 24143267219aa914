#!/usr/bin/env python3
"""The coupling schemes against serial on the tiny end-to-end case
(tests/end_to_end/pullout_tiny.toml), through the real launcher, coupler, FE
and DEM.

A scheme the coupler accepts for a coupled run must give serial's answer:
the peak pull force and the leading-end strain at the peak within 2 % of
serial's (coupler::scheme_tolerance; serial's own spread over two packings
on this case is 0.3 %, docs/speed-vs-error.md, so 2 % is the scheme's error,
not the grains' scatter). The lagged schemes measured +11 % (parallel) and
-30 % (pipelined) here, so the coupler must refuse them in a coupled run,
with the measured error and the override named. Should a lagged scheme be
accepted again by default, this test runs it and holds it to the tolerance.

usage: test_coupling_schemes.py BIN_DIR CASE_TOML WORK_DIR
"""
import json
import os
import shutil
import subprocess
import sys

TOLERANCE = 0.02
failures = []


def check(condition, message):
    print(("ok   " if condition else "FAIL ") + message)
    if not condition:
        failures.append(message)


def fdcosim(bin_dir, *args):
    return subprocess.run([os.path.join(bin_dir, "fdcosim"), *args], capture_output=True, text=True)


def peak_of(bin_dir, case, out, cache, scheme):
    result = fdcosim(bin_dir, "run", case, "--out", out, "--stage-cache", cache, "--set", "coupling.trace=false",
                     "--set", "coupling.scheme=" + scheme)
    if result.returncode != 0:
        sys.exit("FAIL the %s run failed:\n%s%s" % (scheme, result.stdout[-3000:], result.stderr[-3000:]))
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    return summary["peak_pull_force_N"], summary["leading_end_strain_at_peak"]


def main():
    bin_dir, case, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    cache = os.path.join(work, "stages")
    serial = None
    for scheme in ("parallel", "pipelined"):
        checked = fdcosim(bin_dir, "check", case, "--set", "coupling.scheme=" + scheme)
        text = checked.stdout + checked.stderr
        if checked.returncode != 0:
            check("coupling.scheme" in text and "refused for a coupled run" in text,
                  "%s is refused for the coupled case, naming the key" % scheme)
            check("%" in text and "accept_lag_error" in text,
                  "the refusal of %s quotes the measured error and names the override" % scheme)
            continue
        # Accepted: it must meet the tolerance against serial.
        if serial is None:
            serial = peak_of(bin_dir, case, os.path.join(work, "serial"), cache, "serial")
        lagged = peak_of(bin_dir, case, os.path.join(work, scheme), cache, scheme)
        for name, ours, reference in (("peak force", lagged[0], serial[0]), ("strain at the peak", lagged[1], serial[1])):
            error = ours / reference - 1.0
            check(abs(error) <= TOLERANCE, "%s: %s %+.2f %% against serial (tolerance %.0f %%)"
                  % (scheme, name, 100 * error, 100 * TOLERANCE))
    serial_check = fdcosim(bin_dir, "check", case, "--set", "coupling.scheme=serial")
    check(serial_check.returncode == 0, "serial is accepted")
    if failures:
        sys.exit("%d check(s) failed" % len(failures))
    print("all checks passed")


if __name__ == "__main__":
    main()
