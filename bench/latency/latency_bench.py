#!/usr/bin/env python3
"""What network latency costs a coupled run: the tiny pull-out's coupled
steps with both solvers' links through delay_relay.py at 0.1, 1 and 10 ms
one-way delay, for each coupling scheme (bench/latency/README.md).

    latency_bench.py BIN_DIR [--case tests/end_to_end/pullout_tiny.toml]
                     [--end-time 0.002] [--delays 0.1,1,10] [--curve] [--work DIR]

Prints, per scheme and delay, the coupled steps, the wall time per step, the
time per step added against the same run without the relay (tcp loopback),
and the bytes per step each way through the relay. parallel and pipelined
run with coupling.accept_lag_error = true (their error is measured in
docs/speed-vs-error.md; here only their speed matters). --curve runs every
link with CurveZMQ (fresh keys from fdcosim-coupler --keygen), to see what
the encryption adds. Everything runs on
this machine: a busy machine slows every row.
"""
import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def start(argv, log):
    return subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, text=True)


def wait_for_line(path, prefix, proc, seconds=30.0):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        with open(path) as f:
            for line in f:
                if line.startswith(prefix):
                    return line[len(prefix):].strip()
        if proc.poll() is not None:
            break
        time.sleep(0.02)
    sys.exit("%s did not print %s (see %s)" % (proc.args[0], prefix, path))


def prepare(bin_dir, case, end_time, work, stage_cache):
    """The packing stage and the case as run, made by the launcher."""
    out = os.path.join(work, "prepare")
    result = subprocess.run([os.path.join(bin_dir, "fdcosim"), "run", case, "--out", out, "--stage-cache",
                             stage_cache or os.path.join(work, "stages"), "--set", "coupling.trace=false",
                             "--set", "coupling.end_time=%g" % end_time], capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit("the preparing run failed:\n" + result.stdout[-3000:] + result.stderr[-3000:])
    stage = re.search(r"stage packing: (?:saved in|reusing) (\S+?)(?: \(|$)", result.stdout, re.M).group(1)
    with open(os.path.join(out, "case.toml")) as f:
        return f.read(), stage


def case_for(text, scheme, work, security):
    """The case as run with [coupling] scheme set (and the lag accepted), and `security` appended."""
    line = 'scheme = "%s"' % scheme + ("" if scheme == "serial" else "\naccept_lag_error = true")
    text, n = re.subn(r'^scheme = "\w+"$', line, text, count=1, flags=re.M)
    if n != 1:
        sys.exit("the case as run has no [coupling] scheme line to set")
    path = os.path.join(work, "case_%s.toml" % scheme)
    with open(path, "w") as f:
        f.write(text + "\n" + security)
    return path


def coupled_run(bin_dir, case, stage, delay_ms, out):
    """Returns (steps, wall seconds of the coupled steps, bytes up, bytes down)."""
    os.makedirs(out, exist_ok=True)
    logs = {name: open(os.path.join(out, name + ".log"), "w") for name in ("coupler", "relay", "fe", "dem")}
    procs = {"coupler": start([os.path.join(bin_dir, "fdcosim-coupler"), "--case", case, "--out", out,
                               "--endpoint", "tcp://127.0.0.1:*"], logs["coupler"])}
    endpoint = wait_for_line(os.path.join(out, "coupler.log"), "@listening ", procs["coupler"])
    if delay_ms is not None:
        procs["relay"] = start([sys.executable, os.path.join(HERE, "delay_relay.py"), "--listen", "127.0.0.1:0",
                                "--to", endpoint[len("tcp://"):], "--delay-ms", str(delay_ms)], logs["relay"])
        endpoint = "tcp://" + wait_for_line(os.path.join(out, "relay.log"), "@listening ", procs["relay"])
    for solver in ("fe", "dem"):
        procs[solver] = start([os.path.join(bin_dir, "fdcosim-" + solver), "--case", case, "--endpoint", endpoint,
                               "--out", out, "--stage-dir", "packing=" + stage], logs[solver])
    codes = {name: procs[name].wait() for name in ("coupler", "fe", "dem")}
    up = down = 0
    if "relay" in procs:
        procs["relay"].send_signal(signal.SIGTERM)
        procs["relay"].wait()
        up, down = map(int, wait_for_line(os.path.join(out, "relay.log"), "@bytes ", procs["relay"]).split())
    for f in logs.values():
        f.close()
    if any(codes.values()):
        sys.exit("a process failed (%s); logs in %s" % (codes, out))
    with open(os.path.join(out, "coupler.log")) as f:
        done = re.search(r"run complete: (\d+) steps in ([0-9.e+-]+) s", f.read())
    return int(done.group(1)), float(done.group(2)), up, down


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bin_dir")
    parser.add_argument("--case", default=os.path.join(ROOT, "tests", "end_to_end", "pullout_tiny.toml"))
    parser.add_argument("--end-time", type=float, default=0.002, help="simulated s (the tiny case: ~80 steps)")
    parser.add_argument("--delays", default="0.1,1,10", help="one-way delays, ms, comma-separated")
    parser.add_argument("--schemes", default="serial,parallel,pipelined")
    parser.add_argument("--curve", action="store_true", help="secure every link with CurveZMQ")
    parser.add_argument("--stage-cache", help="the stage cache to make or reuse the packing in (default WORK/stages; "
                                              "the paper-resolution case's takes half an hour to make)")
    parser.add_argument("--work", default="results/latency_bench")
    args = parser.parse_args()
    bin_dir = os.path.abspath(args.bin_dir)
    work = os.path.abspath(args.work)
    os.makedirs(work, exist_ok=True)
    text, stage = prepare(bin_dir, os.path.abspath(args.case), args.end_time, work, args.stage_cache)
    security = ""
    if args.curve:
        keys = os.path.join(work, "keys")
        shutil.rmtree(keys, ignore_errors=True)
        security = subprocess.run([os.path.join(bin_dir, "fdcosim-coupler"), "--keygen", keys], capture_output=True,
                                  text=True, check=True).stdout
    print("load average %s; %s, end_time %g s%s" % (" ".join(open("/proc/loadavg").read().split()[:3]),
                                                    os.path.basename(args.case), args.end_time,
                                                    ", CurveZMQ" if args.curve else ""))
    print("%-10s %9s %6s %12s %14s %14s %14s" % ("scheme", "delay_ms", "steps", "ms/step", "added ms/step",
                                                  "bytes/step up", "bytes/step dn"))
    for scheme in args.schemes.split(","):
        case = case_for(text, scheme, work, security)
        steps, direct, _, _ = coupled_run(bin_dir, case, stage, None, os.path.join(work, scheme, "direct"))
        print("%-10s %9s %6d %12.3f %14s %14s %14s" % (scheme, "none", steps, 1e3 * direct / steps, "-", "-", "-"),
              flush=True)
        for delay in [float(d) for d in args.delays.split(",")]:
            n, wall, up, down = coupled_run(bin_dir, case, stage, delay, os.path.join(work, scheme, "%gms" % delay))
            print("%-10s %9g %6d %12.3f %14.3f %14.0f %14.0f" % (scheme, delay, n, 1e3 * wall / n,
                                                                 1e3 * (wall / n - direct / steps), up / n, down / n),
                  flush=True)


if __name__ == "__main__":
    main()
