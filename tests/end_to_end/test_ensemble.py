#!/usr/bin/env python3
"""The tiny pull-out run over two packings ([ensemble] seeds = [1, 2])
through the launcher: the case's answer is the mean of its packings'.

What is checked:

1. A bad seed list ([1, 1]) is refused naming `ensemble.seeds` and the
   repeated seed before anything runs (no output folder is made).
2. The ensemble runs each seed into OUT/seed-S with its own case.toml
   holding `dem.packing.seed = S` and its own pull-out report; the two
   packings are different stages (two entries in the stage cache) and give
   different peaks.
3. OUT/summary.json's peak pull force, displacement and strain at the peak
   are the means of the two runs' (to 1e-12 relative: arithmetic), the
   spread is half their range (the studies' rule for two runs), and
   OUT/report.md and OUT/plots/force_displacement.png are written.
4. `--set dem.packing.seed=2` makes the case one run of that packing, in
   OUT itself, with the same peak as the ensemble's seed-2 run to the last
   bit (the same packing from the cache, the same single-threaded DEM).

Usage: test_ensemble.py BIN_DIR CASE.toml WORK_DIR
"""
import json
import shutil
import subprocess
import sys
from pathlib import Path

ENSEMBLE = """
[ensemble]
seeds = {seeds}
report = "ensemble_report.py {{results}} --case-name {{case}} --wall-time {{wall_time}}"
"""


def fdcosim(bin_dir, *args):
    return subprocess.run([str(bin_dir / "fdcosim"), *map(str, args)], capture_output=True, text=True, timeout=600)


def fail(message, result=None):
    if result is not None:
        message += "\n" + result.stdout[-3000:] + "\n" + result.stderr[-3000:]
    sys.exit("FAIL: " + message)


def summary(folder):
    with open(folder / "summary.json") as fh:
        return json.load(fh)


def main():
    bin_dir, case, work = Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3])
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    cache = work / "stages"
    text = case.read_text()

    bad = work / "bad.toml"
    bad.write_text(text + ENSEMBLE.format(seeds="[1, 1]"))
    result = fdcosim(bin_dir, "run", bad, "--out", work / "bad", "--stage-cache", cache)
    if result.returncode == 0 or "ensemble.seeds" not in result.stderr or "1 is given twice" not in result.stderr:
        fail("a repeated seed is not refused naming ensemble.seeds and the seed", result)
    if (work / "bad").exists() or cache.exists():
        fail("a refused ensemble started something (its output folder or a stage exists)")

    good = work / "case.toml"
    good.write_text(text + ENSEMBLE.format(seeds="[1, 2]"))
    out = work / "out"
    result = fdcosim(bin_dir, "run", good, "--out", out, "--stage-cache", cache)
    if result.returncode != 0:
        fail("the ensemble run failed", result)
    runs = []
    for seed in (1, 2):
        folder = out / ("seed-%d" % seed)
        case_text = (folder / "case.toml").read_text()
        if "seed = %d" % seed not in case_text:
            fail("%s/case.toml does not hold dem.packing.seed = %d" % (folder, seed))
        if not (folder / "report.md").is_file():
            fail("%s has no report.md" % folder)
        runs.append(summary(folder))
    packings = [p for p in cache.iterdir() if p.name.startswith("packing-")]
    if len(packings) != 2:
        fail("expected two packings in the stage cache, found %s" % [p.name for p in packings])
    peaks = [r["peak_pull_force_N"] for r in runs]
    if peaks[0] == peaks[1]:
        fail("the two seeds gave the same peak %r: the seed was not applied" % peaks[0])

    mean = summary(out)
    for key in ("peak_pull_force_N", "leading_end_displacement_at_peak_m", "leading_end_strain_at_peak"):
        expected = 0.5 * (runs[0][key] + runs[1][key])
        if abs(mean[key] - expected) > 1e-12 * abs(expected):
            fail("%s of the ensemble is %r, the mean of its runs %r" % (key, mean[key], expected))
    stats = mean["ensemble"]["statistics"]["peak_pull_force_N"]
    if abs(stats["spread"] - 0.5 * abs(peaks[0] - peaks[1])) > 1e-9 * abs(stats["mean"]) or stats["n"] != 2:
        fail("the peak's spread %r is not half the range of %r" % (stats["spread"], peaks))
    for name in ("report.md", "ensemble.json", "plots/force_displacement.png", "plots/strain.png"):
        if not (out / name).is_file():
            fail("the ensemble wrote no %s" % name)

    one = work / "one"
    result = fdcosim(bin_dir, "run", good, "--out", one, "--stage-cache", cache, "--set", "dem.packing.seed=2")
    if result.returncode != 0:
        fail("the single-seed run failed", result)
    if (one / "seed-2").exists() or "stage packing: reusing" not in result.stdout:
        fail("--set dem.packing.seed=2 did not make one run on the cached packing", result)
    if summary(one)["peak_pull_force_N"] != peaks[1]:
        fail("one run of seed 2 gave %r, the ensemble's seed-2 run %r" % (summary(one)["peak_pull_force_N"], peaks[1]))
    print("PASS: ensemble of seeds 1 and 2: peaks %.1f and %.1f N, mean %.1f N; seed 2 alone %.1f N" % (
        peaks[0], peaks[1], mean["peak_pull_force_N"], summary(one)["peak_pull_force_N"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
