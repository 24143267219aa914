#!/usr/bin/env python3
"""`fdcosim study` end to end on the tiny pull-out (tests/end_to_end/
pullout_tiny.toml, a few seconds a run): a reference (serial) and two
variants, each over seeds 1 and 2, through the real launcher, coupler and
solvers. It checks what README "Studies" promises:

1. every run goes through `fdcosim run` and the stage cache is shared: the
   variant "parallel" reuses the packing the reference made for the same
   seed (same stage key), "friction40" (another dem.soil) makes its own;
2. progress: each run is announced as k of N, with the study's ETA;
3. an interrupted study resumes: the study process is killed (SIGKILL, as a
   crash) while "friction40" seed 1 makes its packing; no process is left
   behind, that run has no completion record, and the rerun does not redo
   the four completed runs (their records are untouched) but redoes that one;
4. the records: particles, coupling steps and FE substeps are those of the
   coupler's and the DEM's logs, the stages made or reused as the launcher said;
5. the analysis: the reference's errors are 0, "parallel"'s peak-force
   error is (mean of its two summary.json peaks - the reference's) / the
   reference's, its significance |difference| > half-range_v + half-range_ref,
   both recomputed here from the summary files (to 1e-12 relative: the same
   few float operations in another order); study.md, study.csv, runs.csv,
   study.json and pareto.png are written.

usage: test_study_runner.py BIN_DIR CASE_TOML WORK_DIR
"""
import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

failures = []


def check(condition, message):
    print(("ok   " if condition else "FAIL ") + message, flush=True)
    if not condition:
        failures.append(message)


def processes_in(work):
    """Pids of the processes whose command line names the work folder."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            with open("/proc/%s/cmdline" % pid, "rb") as fh:
                if work.encode() in fh.read():
                    found.append(int(pid))
        except OSError:
            pass
    return found


def wait_gone(work, seconds):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if not processes_in(work):
            return True
        time.sleep(0.2)
    return False


def record(out, variant, seed):
    path = os.path.join(out, "runs", variant, "seed-%d" % seed, "study-run.json")
    if not os.path.exists(path):
        return None, None
    with open(path) as fh:
        return json.load(fh), os.stat(path).st_mtime_ns


def peak(out, variant, seed):
    with open(os.path.join(out, "runs", variant, "seed-%d" % seed, "summary.json")) as fh:
        return json.load(fh)["peak_pull_force_N"]


def main():
    bin_dir, case, work = sys.argv[1:4]
    work = os.path.abspath(work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    out, cache = os.path.join(work, "out"), os.path.join(work, "cache")
    study_file = os.path.join(work, "tiny.toml")
    with open(study_file, "w") as fh:
        fh.write('[study]\nname = "tiny"\ncase = "%s"\nseeds = [1, 2]\n'
                 'set = { "coupling.trace" = false }   # the trace is the end-to-end test\'s\n'
                 '[reference]\nname = "serial"\n'
                 '[[variants]]\nname = "parallel"\nset = { "coupling.scheme" = "parallel", "coupling.accept_lag_error" = true }\n'
                 '[[variants]]\nname = "friction40"\nset = { dem.soil.friction_angle = 40.0 }\n'
                 % os.path.abspath(case))
    command = [os.path.join(bin_dir, "fdcosim"), "study", study_file, "--out", out, "--stage-cache", cache]

    # The first invocation, killed while friction40 seed 1 makes its packing.
    begin = time.monotonic()
    first = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)
    first_output = []
    killed = False
    victim_log = os.path.join(out, "runs", "friction40", "seed-1", "launcher.log")
    for line in first.stdout:
        print("  | " + line, end="", flush=True)
        first_output.append(line)
        if line.startswith("[5/6] friction40, seed 1: running"):
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                if os.path.exists(victim_log) and "stage packing: running" in open(victim_log).read():
                    break
                time.sleep(0.05)
            os.kill(first.pid, signal.SIGKILL)
            # mid-variant: its packing had begun and the run had not completed
            killed = "stage packing: running" in open(victim_log).read() and \
                record(out, "friction40", 1)[0] is None
            break
    first.wait()
    first_text = "".join(first_output)
    check(killed, "the study was killed during friction40 seed 1's packing")
    check(wait_gone(work, 30), "no process of the study is left behind (its runs die with it)")
    for k, name in enumerate(["serial, seed 1", "serial, seed 2", "parallel, seed 1", "parallel, seed 2"], 1):
        check(re.search(r"^\[%d/6\] %s: running" % (k, re.escape(name)), first_text, re.M) is not None,
              "[%d/6] %s is announced as k of N" % (k, name))
    check("study ETA" in first_text, "the study's ETA is shown")
    before = {}
    for variant in ("serial", "parallel"):
        for seed in (1, 2):
            before[(variant, seed)] = record(out, variant, seed)
    check(all(r is not None for r, _ in before.values()), "the four runs before the kill have their records")
    check(record(out, "friction40", 1)[0] is None, "the killed run has no completion record")

    # The rerun resumes.
    second = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
    print("".join("  | " + l + "\n" for l in second.stdout.splitlines()))
    check(second.returncode == 0, "the resumed study completes (exit %d)" % second.returncode)
    for k, (variant, seed) in enumerate(before, 1):
        check("[%d/6] %s, seed %d: done before with the same inputs, not rerun" % (k, variant, seed) in second.stdout,
              "the rerun says %s seed %d is not rerun" % (variant, seed))
        check(record(out, variant, seed)[1] == before[(variant, seed)][1],
              "%s seed %d's record is untouched" % (variant, seed))
    check("[5/6] friction40, seed 1: running" in second.stdout and "[6/6] friction40, seed 2: running" in second.stdout,
          "the interrupted run and the one after it are run")
    print("study wall time: %.0f s" % (time.monotonic() - begin))

    # 1 and 4: stages and logs.
    recs = {(v, s): record(out, v, s)[0] for v in ("serial", "parallel", "friction40") for s in (1, 2)}
    for seed in (1, 2):
        made, reused, own = recs[("serial", seed)], recs[("parallel", seed)], recs[("friction40", seed)]
        check(made["stages"]["packing"]["status"] == "made", "serial seed %d makes its packing" % seed)
        check(reused["stages"]["packing"]["status"] == "reused" and
              reused["stages"]["packing"]["key"] == made["stages"]["packing"]["key"],
              "parallel seed %d reuses serial's packing (same key)" % seed)
        check(own["stages"]["packing"]["status"] == "made" and
              own["stages"]["packing"]["key"] != made["stages"]["packing"]["key"],
              "friction40 seed %d makes a packing of its own" % seed)
    check(recs[("serial", 1)]["stages"]["packing"]["key"] != recs[("serial", 2)]["stages"]["packing"]["key"],
          "each seed has its own packing")
    for (variant, seed), r in recs.items():
        folder = os.path.join(out, "runs", variant, "seed-%d" % seed)
        coupler_log = open(os.path.join(folder, "logs", "coupler.log")).read()
        m = re.search(r"FE subcycles (\d+)\), (\d+) steps", coupler_log)
        particles = re.search(r"packing .*: (\d+) particles", open(os.path.join(folder, "logs", "dem.log")).read())
        expected = (int(particles.group(1)), int(m.group(2)), int(m.group(1)) * int(m.group(2)))
        got = (r["particles"], r["coupling_steps"], r["fe_substeps"])
        check(got == expected,
              "%s seed %d: particles, steps, FE substeps %s are the logs' %s" % (variant, seed, got, expected))
        t = r["timings"]
        check(all(t[k] > 0 for k in ("wall_s", "stage_s", "run_s")) and
              abs(t["stage_s"] + t["run_s"] + t["report_s"] - t["wall_s"]) < 1e-6,
              "%s seed %d: stage + run + report = wall" % (variant, seed))

    # 5: the analysis.
    with open(os.path.join(out, "study.json")) as fh:
        result = json.load(fh)
    variants = {v["name"]: v for v in result["variants"]}
    ref_peaks = [peak(out, "serial", s) for s in (1, 2)]
    par_peaks = [peak(out, "parallel", s) for s in (1, 2)]
    ref_mean, par_mean = sum(ref_peaks) / 2, sum(par_peaks) / 2
    ref_spread, par_spread = abs(ref_peaks[0] - ref_peaks[1]) / 2, abs(par_peaks[0] - par_peaks[1]) / 2
    error = variants["parallel"]["errors"]["peak_pull_force_N"]
    expected = (par_mean - ref_mean) / ref_mean
    check(abs(error["relative"] - expected) <= 1e-12 * abs(expected) + 1e-15,
          "parallel's peak error %.6g = %.6g from the summaries" % (error["relative"], expected))
    check(error["significant"] == (abs(par_mean - ref_mean) > par_spread + ref_spread),
          "its significance follows |d| > spread_v + spread_ref")
    stat = variants["serial"]["stats"]["peak_pull_force_N"]
    check(abs(stat["spread"] - ref_spread) <= 1e-12 * ref_mean, "the reference's spread is half its range")
    check(all(e["difference"] == 0 and e["significant"] is False
              for e in variants["serial"]["errors"].values() if e["difference"] is not None),
          "the reference's errors against itself are 0, not significant")
    check(result["spread"] == "half the range", "the spread is said to be half the range (2 seeds)")
    check(set(result["cheapest_within"]) == {"5%", "2%"} and result["pareto"], "cheapest and Pareto front given")
    md = open(os.path.join(out, "study.md")).read()
    check(all(n in md for n in ("| **serial** (reference)", "| parallel |", "| friction40 |", "curve RMS",
                                "Cheapest within 5 %", "Cheapest within 2 %", "pareto.png")), "study.md has the table")
    with open(os.path.join(out, "study.csv")) as fh:
        check([row["variant"] for row in csv.DictReader(fh)] == ["serial", "parallel", "friction40"],
              "study.csv has a row per variant")
    with open(os.path.join(out, "runs.csv")) as fh:
        check(len(list(csv.DictReader(fh))) == 6, "runs.csv has a row per run")
    with open(os.path.join(out, "pareto.png"), "rb") as fh:
        check(fh.read(8) == b"\x89PNG\r\n\x1a\n", "pareto.png is a PNG")
    check(wait_gone(work, 10), "nothing is left running")

    print("%d failure(s)" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
