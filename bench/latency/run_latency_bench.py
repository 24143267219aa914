#!/usr/bin/env python3
"""The cost of network latency on a coupled run (bench/latency/README.md).

For each coupling scheme and each round-trip time, runs the end-to-end tiny
pull-out (tests/end_to_end/pullout_tiny.toml) with the coupler here and
both solvers behind a delaying TCP relay (delay_relay.py: half the RTT each
way), and prints the wall time per coupled step, its increase over the
same scheme without delay, and the bytes sent per step (both directions,
both solvers). The launcher runs the case with [placement] fe = dem =
"manual" (so it makes the stage, starts the coupler and prints the solvers'
commands); this script starts the solvers with their endpoint pointed at
the relay.

usage: run_latency_bench.py BIN_DIR [--case CASE] [--rtt-ms 0,0.1,1,10]
                            [--schemes serial,parallel,pipelined] [--work DIR]
"""
import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def run_once(args, scheme, rtt_ms, work, port):
    out = os.path.join(work, f"{scheme}-{rtt_ms}ms")
    coupler_port, relay_port = port, port + 1
    relay_stats = os.path.join(work, f"relay-{scheme}-{rtt_ms}.json")
    relay = subprocess.Popen([sys.executable, os.path.join(HERE, "delay_relay.py"), str(relay_port), "127.0.0.2",
                              str(coupler_port), str(rtt_ms / 2.0), "--stats", relay_stats])
    sets = ['placement.fe="manual"', 'placement.dem="manual"', f"coupling.endpoint=tcp://127.0.0.2:{coupler_port}",
            f"coupling.scheme={scheme}", "coupling.accept_lag_error=true", "coupling.trace=false",
            "coupling.timeout=30"]
    command = [os.path.join(args.bin_dir, "fdcosim"), "run", args.case, "--out", out, "--stage-cache",
               os.path.join(work, "stages")]
    for s in sets:
        command += ["--set", s]
    launcher = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    solvers, pending, lines = [], False, []
    for line in launcher.stdout:
        lines.append(line)
        if "start it on its host now" in line:
            pending = True
            continue
        if pending:
            pending = False
            argv = line.split()
            argv[argv.index("--endpoint") + 1] = f"tcp://127.0.0.1:{relay_port}"
            solvers.append(subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    launcher.wait()
    for solver in solvers:
        solver.wait(timeout=60)
    relay.send_signal(signal.SIGTERM)
    relay.wait(timeout=10)
    text = "".join(lines)
    found = re.search(r"run complete: (\d+) steps in ([0-9.e+-]+) s", text)
    if launcher.returncode != 0 or not found:
        raise RuntimeError(f"{scheme} at {rtt_ms} ms failed:\n" + text[-2000:])
    steps, seconds = int(found.group(1)), float(found.group(2))
    with open(relay_stats) as f:
        traffic = json.load(f)
    return steps, seconds, (traffic["bytes_up"] + traffic["bytes_down"]) / steps


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("bin_dir")
    parser.add_argument("--case", default=os.path.join(ROOT, "tests", "end_to_end", "pullout_tiny.toml"))
    parser.add_argument("--rtt-ms", default="0,0.1,1,10")
    parser.add_argument("--schemes", default="serial,parallel,pipelined")
    parser.add_argument("--work", default=os.path.join("results", "bench-latency"))
    args = parser.parse_args()
    work = os.path.abspath(args.work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    rtts = [float(r) for r in args.rtt_ms.split(",")]
    print(f"{'scheme':>10} {'RTT ms':>7} {'steps':>6} {'ms/step':>8} {'vs 0 ms':>8} {'bytes/step':>11}")
    port = 27000 + os.getpid() % 1000 * 4
    for scheme in args.schemes.split(","):
        base = None
        for rtt in rtts:
            steps, seconds, per_step_bytes = run_once(args, scheme, rtt, work, port)
            port += 2
            per_step = 1e3 * seconds / steps
            base = per_step if base is None else base
            print(f"{scheme:>10} {rtt:>7g} {steps:>6} {per_step:>8.3f} {per_step / base:>7.2f}x {per_step_bytes:>11.0f}",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
