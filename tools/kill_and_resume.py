#!/usr/bin/env python3
"""Fault injection for coupled checkpoints: kill one process of a coupled run
with SIGKILL at a random moment, resume it with `fdcosim run --resume`, and
compare the resumed run's results with those of the same run left alone.

For each trial the victim is the coupler, the FE, the DEM or the launcher
(in turn, in an order shuffled by --seed), killed at a random time between
its first complete checkpoint and 85 % of the time the run left alone's
processes ran (a trial whose run ended before its kill is not counted, and
another is made).
After the kill every process of the run must be gone within 15 s (none left
hanging), and the resume must end the run. The comparison, at the same
thread count, is exact:

- summary.json: every number except the wall-clock ones (wall_time_s, and
  the `compared` list, which holds paths);
- dem_interface.csv and dem_energy.csv: byte for byte (no gap, no repeated
  row);
- fe.h5: every dataset of /series (the FE's time series), bit for bit;
- the soil snapshots: the same frames, with the same particle positions.

Prints one row per trial and, at the end, the cost of a checkpoint (its
bytes, and the run's wall time with and without checkpoints is the bench's
business: bench/checkpoint/README.md).

With --full-disk (root: it mounts a tmpfs) one more run writes into a small
file system that is filled up once its first checkpoint is complete: the run
must stop naming the full disk, leave its last complete checkpoint intact,
and, once space is freed, resume to the same results.

usage: kill_and_resume.py BIN_DIR CASE --work DIR [--trials N] [--seed S]
                          [--every-steps K] [--full-disk] [--set KEY=VALUE ...]
exit status 0 when every trial's results equal the uninterrupted run's.
"""
import argparse
import glob
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

PROGRAMS = {"coupler": "fdcosim-coupler", "fe": "fdcosim-fe", "dem": "fdcosim-dem"}
WALL_CLOCK_KEYS = {"wall_time_s", "compared"}


def run_command(bin_dir, case, out, sets, extra, stage_cache):
    command = [os.path.join(bin_dir, "fdcosim"), "run", case, "--stage-cache", stage_cache]
    for s in sets:
        command += ["--set", s]
    return command + extra + (["--out", out] if "--resume" not in extra else [out])


def processes_of(out):
    """pid -> program name of every live process whose command line names `out`."""
    found = {}
    for cmdline in glob.glob("/proc/[0-9]*/cmdline"):
        try:
            with open(cmdline, "rb") as f:
                args = f.read().split(b"\0")
        except OSError:
            continue
        if any(a.decode(errors="replace") == out for a in args) and args[0]:
            found[int(cmdline.split("/")[2])] = os.path.basename(args[0].decode(errors="replace"))
    return found


def complete_checkpoints(out):
    return sorted(glob.glob(os.path.join(out, "checkpoints", "step-*[0-9]", "manifest.json")))


def numbers_of(summary, prefix=""):
    flat = {}
    if isinstance(summary, dict):
        for key, value in summary.items():
            if key in WALL_CLOCK_KEYS:
                continue
            flat.update(numbers_of(value, prefix + key + "."))
    elif isinstance(summary, list):
        for k, value in enumerate(summary):
            flat.update(numbers_of(value, prefix + str(k) + "."))
    else:
        flat[prefix.rstrip(".")] = summary
    return flat


def differences(reference, trial):
    """What differs between two results folders (empty: equal as stated above)."""
    found = []
    with open(os.path.join(reference, "summary.json")) as f:
        a = numbers_of(json.load(f))
    with open(os.path.join(trial, "summary.json")) as f:
        b = numbers_of(json.load(f))
    for key in sorted(set(a) | set(b)):
        if a.get(key) != b.get(key):
            found.append(f"summary.json {key}: {a.get(key)} against {b.get(key)}")
    for name in ("dem_interface.csv", "dem_energy.csv"):
        ref_path, trial_path = os.path.join(reference, name), os.path.join(trial, name)
        if not os.path.exists(ref_path):
            continue
        with open(ref_path, "rb") as f:
            ref_bytes = f.read()
        with open(trial_path, "rb") as f:
            trial_bytes = f.read()
        if ref_bytes != trial_bytes:
            rows = (ref_bytes.count(b"\n"), trial_bytes.count(b"\n"))
            found.append(f"{name}: {rows[0]} rows against {rows[1]}, not byte-identical")
    with h5py.File(os.path.join(reference, "fe.h5"), "r") as fa, h5py.File(os.path.join(trial, "fe.h5"), "r") as fb:
        for name in fa["series"]:
            x, y = fa["series"][name][()], fb["series"][name][()] if name in fb["series"] else None
            if y is None or x.shape != y.shape or not np.array_equal(x, y):
                found.append(f"fe.h5 /series/{name} differs")
    ref_frames = sorted(os.path.basename(p) for p in glob.glob(os.path.join(reference, "snapshots", "*.h5")))
    trial_frames = sorted(os.path.basename(p) for p in glob.glob(os.path.join(trial, "snapshots", "*.h5")))
    if ref_frames != trial_frames:
        found.append(f"snapshots: {ref_frames} against {trial_frames}")
    else:
        for frame in ref_frames:
            with h5py.File(os.path.join(reference, "snapshots", frame), "r") as fa, \
                    h5py.File(os.path.join(trial, "snapshots", frame), "r") as fb:
                if not np.array_equal(fa["particles/position"][()], fb["particles/position"][()]):
                    found.append(f"snapshots/{frame}: particle positions differ")
    return found


def full_disk_trial(args, work, reference, sets, stage_cache):
    """The run fills its disk after its first checkpoint; returns the problems found."""
    disk = os.path.join(work, "small-disk")
    os.makedirs(disk, exist_ok=True)
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256m", "tmpfs", disk], capture_output=True, text=True)
    if mounted.returncode != 0:
        print(f"full disk: skipped, cannot mount a tmpfs ({mounted.stderr.strip() or 'not root?'})")
        return None
    try:
        out = os.path.join(disk, "run")
        launcher = subprocess.Popen(run_command(args.bin_dir, args.case, out, sets, [], stage_cache),
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        while not complete_checkpoints(out) and launcher.poll() is None:
            time.sleep(0.02)
        filler = os.path.join(disk, "filler")
        if launcher.poll() is not None:
            print("full disk: the run ended before its disk could be filled")
            return ["the run ended before its first checkpoint"]
        with open(filler, "wb", buffering=0) as f:
            try:
                while True:
                    f.write(b"\0" * (1 << 20))
            except OSError:
                pass
            try:
                while True:
                    f.write(b"\0" * 4096)
            except OSError:
                pass
        output, _ = launcher.communicate(timeout=120)
        problems = []
        if launcher.returncode == 0:
            problems.append("the run on a full disk ended with status 0")
        elif "No space left on device" not in output:
            problems.append("the run on a full disk stopped without naming it: " + output.strip().splitlines()[-1])
        kept = complete_checkpoints(out)
        if not kept:
            problems.append("no complete checkpoint left after the disk filled")
        os.remove(filler)
        resumed = subprocess.run(run_command(args.bin_dir, args.case, out, sets, ["--resume"], stage_cache),
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if resumed.returncode != 0:
            problems.append("the resume after freeing the disk failed: " + resumed.stdout.strip().splitlines()[-1])
        else:
            problems += differences(reference, out)
        stop_line = next((line for line in output.splitlines() if "No space left on device" in line), "")
        print(f"full disk: stopped with status {launcher.returncode}: {stop_line.strip()[:160]}")
        print("full disk: " + ("resumed after freeing space, equal to the run left alone" if not problems
                               else "PROBLEMS: " + "; ".join(problems[:3])))
        if problems:
            print("full disk: the run's last lines:\n    " + "\n    ".join(output.strip().splitlines()[-12:]))
        return problems
    finally:
        subprocess.run(["umount", disk], capture_output=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("bin_dir")
    parser.add_argument("case")
    parser.add_argument("--work", required=True, help="folder for the runs (emptied first)")
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--every-steps", type=int, default=250, help="[checkpoint] every_steps of the runs")
    parser.add_argument("--full-disk", action="store_true", help="also the full-disk trial (needs root)")
    parser.add_argument("--set", action="append", default=[], help="more --set overrides for every run")
    args = parser.parse_args()

    work = os.path.abspath(args.work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    stage_cache = os.path.join(work, "stages")
    # A traced run cannot be resumed (the trace of a killed run may be torn).
    sets = ["coupling.trace=false", f"checkpoint.every_steps={args.every_steps}", "checkpoint.keep=2"] + args.set
    rng = random.Random(args.seed)

    reference = os.path.join(work, "reference")
    # The packing stage first, so that the reference's duration is the coupled run's.
    subprocess.run(run_command(args.bin_dir, args.case, os.path.join(work, "warm"), sets, [], stage_cache),
                   check=True, stdout=subprocess.DEVNULL)
    # The kills fall while the processes run: before the launcher's report.
    begin = time.monotonic()
    reference_run = subprocess.Popen(run_command(args.bin_dir, args.case, reference, sets, [], stage_cache),
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    reference_seconds = None
    for line in reference_run.stdout:
        if line.startswith("fdcosim: run complete") and reference_seconds is None:
            reference_seconds = time.monotonic() - begin
    if reference_run.wait() != 0 or reference_seconds is None:
        raise SystemExit("the run left alone failed")
    checkpoint_bytes = 0
    for manifest in complete_checkpoints(reference)[-1:]:
        with open(manifest) as f:
            parts = json.load(f)["parts"]
        checkpoint_bytes = sum(p["bytes"] for files in parts.values() for p in files)
    print(f"run left alone: its processes ran {reference_seconds:.1f} s (the stage reused); a checkpoint holds "
          f"{checkpoint_bytes / 1e6:.2f} MB")

    # Trials whose run ended before its kill are not counted; the next
    # victims make up for them (at most three attempts per trial).
    victims = []
    while len(victims) < 3 * args.trials:
        block = ["coupler", "fe", "dem", "launcher"]
        rng.shuffle(block)
        victims += block
    print(f"{'trial':>5} {'victim':>8} {'killed at':>9} {'gone in':>7} {'resumed at':>10} {'resume':>7}  result")
    failures = counted = 0
    for trial, victim in enumerate(victims):
        if counted == args.trials:
            break
        out = os.path.join(work, f"trial-{trial:02d}")
        log = open(os.path.join(work, f"trial-{trial:02d}.log"), "w")
        started = time.monotonic()
        launcher = subprocess.Popen(run_command(args.bin_dir, args.case, out, sets, [], stage_cache), stdout=log,
                                    stderr=subprocess.STDOUT)
        while not complete_checkpoints(out) and launcher.poll() is None:
            time.sleep(0.05)
        first_checkpoint = time.monotonic() - started
        kill_at = rng.uniform(first_checkpoint, max(first_checkpoint, 0.85 * reference_seconds))
        while time.monotonic() - started < kill_at and launcher.poll() is None:
            time.sleep(0.01)
        if launcher.poll() is not None:
            print(f"{trial:>5} {victim:>8}  the run ended before the kill ({launcher.returncode}); not counted")
            continue
        pid = launcher.pid if victim == "launcher" else next(
            (p for p, name in processes_of(out).items() if name == PROGRAMS[victim]), None)
        if pid is None:
            print(f"{trial:>5} {victim:>8}  not running at {kill_at:.1f} s; not counted")
            launcher.wait()
            continue
        os.kill(pid, signal.SIGKILL)
        killed = time.monotonic()
        launcher.wait(timeout=60)
        while processes_of(out) and time.monotonic() - killed < 15.0:
            time.sleep(0.05)
        gone = time.monotonic() - killed
        left = processes_of(out)
        for p in left:
            os.kill(p, signal.SIGKILL)
        resume_begin = time.monotonic()
        resumed = subprocess.run(run_command(args.bin_dir, args.case, out, sets, ["--resume"], stage_cache),
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        resume_seconds = time.monotonic() - resume_begin
        log.write(resumed.stdout)
        log.close()
        step = next((line.split("step ")[1].split(" ")[0] for line in resumed.stdout.splitlines()
                     if "resuming from the checkpoint of step" in line), "?")
        if left:
            problems = [f"{len(left)} process(es) still running 15 s after the kill: {sorted(left.values())}"]
        elif resumed.returncode != 0:
            problems = [f"the resume failed ({resumed.returncode}): " + resumed.stdout.strip().splitlines()[-1]]
        else:
            problems = differences(reference, out)
        failures += bool(problems)
        counted += 1
        print(f"{trial:>5} {victim:>8} {kill_at:>8.1f}s {gone:>6.1f}s {step:>10} {resume_seconds:>6.1f}s  "
              + ("equal" if not problems else "DIFFERS: " + "; ".join(problems[:3])), flush=True)
    print(f"{counted - failures} of {counted} trials equal to the run left alone")
    disk_problems = full_disk_trial(args, work, reference, sets, stage_cache) if args.full_disk else None
    return 1 if failures or (counted == 0 and args.trials > 0) or disk_problems else 0


if __name__ == "__main__":
    sys.exit(main())
