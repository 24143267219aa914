#!/usr/bin/env python3
"""The tiny pull-out (tests/end_to_end/pullout_tiny.toml) with the coupler,
the FE and the DEM on three hosts: three network namespaces, each joined by
a veth pair to a bridge in a fourth (the switch), addresses 10.77.0.1-3.
Real executables only, over tcp://10.77.0.1:PORT.

1. The run across the namespaces, secured with CurveZMQ (keys from
   fdcosim-coupler --keygen, [coupling.security] curve = true), gives
   bitwise the results of the same case run locally over ipc by the
   launcher (same build, same thread count: the DEM's threads = 1 and the
   FE's single thread; the link carries the same numbers whatever the
   transport or the encryption, so nothing may differ): the FE's pull-force
   series (fe.h5 series/pull_force), its fe_summary.json but for wall-clock
   entries, and the DEM's dem_interface.csv; the coupler refused nobody.
2. The DEM host's link is cut mid-run (ip link set VETH down on the
   switch's side): every process must stop on its own, non-zero, the
   coupler naming the participant it lost, within STOP_BOUND seconds of
   the cut, the DEM naming the coupler it lost. The bound: ZeroMQ's heartbeat drops a silent peer after 3 s
   (heartbeat_timeout, coupler.cpp and participant_link.cpp) and the
   [coupling] timeout (5 s) stops a solver that hears nothing, so 8 s plus
   2 s for the processes to write their output and exit. No process may be
   left running.

Needs root (ip netns add); without it the test is skipped (exit 77) with
the reason printed. The namespaces are removed whatever happens.

usage: test_tcp_namespaces.py BIN_DIR CASE_TOML WORK_DIR
"""
import json
import os
import re
import shutil
import subprocess
import sys
import time

import h5py
import numpy as np

SKIP = 77
PORT = 5577
PREFIX = "fdcnet%d" % os.getpid()  # namespaces and links of this run only
HOSTS = {"coupler": "10.77.0.1", "fe": "10.77.0.2", "dem": "10.77.0.3"}
SWITCH = PREFIX + "sw"
ENDPOINT = "tcp://%s:%d" % (HOSTS["coupler"], PORT)
HEARTBEAT_TIMEOUT = 3.0  # s, ZMTP heartbeat_timeout of both sides
COUPLING_TIMEOUT = 5.0   # s, [coupling] timeout (the case's default)
STOP_BOUND = HEARTBEAT_TIMEOUT + COUPLING_TIMEOUT + 2.0
failures = []


def check(condition, message):
    print(("ok   " if condition else "FAIL ") + message, flush=True)
    if not condition:
        failures.append(message)


def namespace(host):
    return PREFIX + host


def veth(host):
    return "v%d%s" % (os.getpid() % 100000, host[:3])  # the switch's end; at most 15 characters


def ip(*args, check_status=True):
    result = subprocess.run(["ip", *args], capture_output=True, text=True)
    if check_status and result.returncode != 0:
        raise RuntimeError("ip %s: %s" % (" ".join(args), result.stderr.strip()))
    return result


def make_network():
    ip("netns", "add", SWITCH)
    ip("-n", SWITCH, "link", "add", "br0", "type", "bridge")
    ip("-n", SWITCH, "link", "set", "br0", "up")
    for host, address in HOSTS.items():
        ns = namespace(host)
        ip("netns", "add", ns)
        ip("-n", SWITCH, "link", "add", veth(host), "type", "veth", "peer", "name", "eth0", "netns", ns)
        ip("-n", SWITCH, "link", "set", veth(host), "master", "br0", "up")
        ip("-n", ns, "addr", "add", address + "/24", "dev", "eth0")
        ip("-n", ns, "link", "set", "eth0", "up")
        ip("-n", ns, "link", "set", "lo", "up")


def remove_network():
    for ns in [namespace(h) for h in HOSTS] + [SWITCH]:
        ip("netns", "del", ns, check_status=False)


def in_namespace(host, argv, log):
    return subprocess.Popen(["ip", "netns", "exec", namespace(host), *argv], stdout=log, stderr=subprocess.STDOUT,
                            text=True)


class Hosts:
    """The three processes of one run, each in its namespace, logs in out/logs."""

    def __init__(self, bin_dir, case, out, stage):
        self.out = out
        os.makedirs(os.path.join(out, "logs"), exist_ok=True)
        self.logs = {h: open(os.path.join(out, "logs", h + ".log"), "w") for h in HOSTS}
        self.procs = {}
        self.procs["coupler"] = in_namespace(
            "coupler", [os.path.join(bin_dir, "fdcosim-coupler"), "--case", case, "--out", out, "--endpoint", ENDPOINT],
            self.logs["coupler"])
        self.wait_for("coupler", "@listening", 20.0)
        for host, program in (("fe", "fdcosim-fe"), ("dem", "fdcosim-dem")):
            self.procs[host] = in_namespace(host, [os.path.join(bin_dir, program), "--case", case, "--endpoint", ENDPOINT,
                                                   "--out", out, "--stage-dir", "packing=" + stage], self.logs[host])

    def log(self, host):
        if not self.logs[host].closed:
            self.logs[host].flush()
        with open(os.path.join(self.out, "logs", host + ".log")) as f:
            return f.read()

    def wait_for(self, host, text, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if text in self.log(host):
                return True
            if self.procs[host].poll() is not None:
                break
            time.sleep(0.05)
        raise RuntimeError("%s did not print %r within %g s:\n%s" % (host, text, seconds, self.log(host)[-2000:]))

    def wait_all(self, seconds):
        """Exit codes and exit times (s after the call); None for a process still running."""
        begin = time.monotonic()
        codes, times = {}, {}
        while time.monotonic() - begin < seconds and len(codes) < len(self.procs):
            for host, proc in self.procs.items():
                if host not in codes and proc.poll() is not None:
                    codes[host], times[host] = proc.returncode, time.monotonic() - begin
            time.sleep(0.02)
        return {h: codes.get(h) for h in self.procs}, times

    def kill_left(self):
        left = [h for h, p in self.procs.items() if p.poll() is None]
        for host in left:
            self.procs[host].kill()
            self.procs[host].wait()
        for f in self.logs.values():
            f.close()
        return left


def fe_results(out):
    with h5py.File(os.path.join(out, "fe.h5"), "r") as h5:
        pull = h5["series/pull_force"][()]
    with open(os.path.join(out, "fe_summary.json")) as f:
        summary = json.load(f)
    # Wall-clock entries depend on the machine's load, not on the coupling.
    summary = {k: v for k, v in summary.items() if "wall" not in k and "seconds" not in k}
    with open(os.path.join(out, "dem_interface.csv"), "rb") as f:
        interface = f.read()
    return pull, summary, interface


def local_reference(bin_dir, case, work):
    """The launcher's local ipc run; returns its output folder, the case as run and the packing stage."""
    out = os.path.join(work, "local")
    result = subprocess.run([os.path.join(bin_dir, "fdcosim"), "run", case, "--out", out, "--stage-cache",
                             os.path.join(work, "stages"), "--set", "coupling.trace=false"],
                            capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit("FAIL the local run failed:\n%s%s" % (result.stdout[-3000:], result.stderr[-3000:]))
    stage = re.search(r"stage packing: (?:saved in|reusing) (\S+?)(?: \(|$)", result.stdout, re.M)
    if not stage:
        sys.exit("FAIL the launcher did not say where the packing stage is:\n" + result.stdout[-3000:])
    return out, os.path.join(out, "case.toml"), stage.group(1)


def secured_case(bin_dir, case, work):
    """The case with [coupling.security] lines for a fresh key set."""
    keys = subprocess.run([os.path.join(bin_dir, "fdcosim-coupler"), "--keygen", os.path.join(work, "keys")],
                          capture_output=True, text=True, check=True).stdout
    secured = os.path.join(work, "secured.toml")
    with open(case) as f, open(secured, "w") as out:
        out.write(f.read() + "\n" + keys)
    return secured


def run_across_hosts(bin_dir, case, stage, work, reference):
    """Returns the run's wall time, s."""
    out = os.path.join(work, "hosts")
    hosts = Hosts(bin_dir, case, out, stage)
    try:
        codes, times = hosts.wait_all(300.0)
    finally:
        left = hosts.kill_left()
    check(not left, "the run across the namespaces ended by itself (left running: %s)" % left)
    check(all(c == 0 for c in codes.values()), "every process exited 0: %s" % codes)
    if any(c != 0 for c in codes.values()):
        for host in HOSTS:
            print("---- %s\n%s" % (host, hosts.log(host)[-1500:]))
        return 0.0
    pull, summary, interface = fe_results(out)
    ref_pull, ref_summary, ref_interface = reference
    check(pull.shape == ref_pull.shape and np.array_equal(pull, ref_pull),
          "the pull-force series over tcp between namespaces equals the local ipc run's bitwise (%d samples)"
          % len(pull))
    check(summary == ref_summary, "fe_summary.json equals the local run's (but for wall-clock entries)")
    check(interface == ref_interface, "dem_interface.csv equals the local run's byte for byte")
    check("CurveZMQ on: 2 authorized client key(s)" in hosts.log("coupler"), "the coupler ran with CurveZMQ")
    check("refused" not in hosts.log("coupler"), "the secured coupler refused no connection")
    return max(times.values())


def cut_dem_link(bin_dir, case, stage, work, run_seconds):
    out = os.path.join(work, "cut")
    hosts = Hosts(bin_dir, case, out, stage)
    try:
        hosts.wait_for("coupler", "@progress", 60.0)  # START sent: both solvers joined
        time.sleep(0.2 * run_seconds)  # well inside the run (its wall time includes the start)
        check(all(p.poll() is None for p in hosts.procs.values()), "all three processes run when the link is cut")
        ip("-n", SWITCH, "link", "set", veth("dem"), "down")
        codes, times = hosts.wait_all(STOP_BOUND + 20.0)
    finally:
        left = hosts.kill_left()
    check(not left, "no process is left running after the DEM's link is cut (left: %s)" % left)
    print("stop times after the cut: " + ", ".join("%s %.2f s (exit %s)" % (h, times.get(h, float("nan")), codes[h])
                                                   for h in HOSTS))
    for host in HOSTS:
        check(codes[host] not in (None, 0), "%s exited non-zero (%s)" % (host, codes[host]))
        check(times.get(host, 1e9) <= STOP_BOUND, "%s stopped within %.0f s of the cut (%.2f s)"
              % (host, STOP_BOUND, times.get(host, float("nan"))))
    coupler_log = hosts.log("coupler")
    check("participant dem" in coupler_log, "the coupler names the participant it lost:\n    " +
          next((l for l in coupler_log.splitlines() if "error" in l), "(no error line)"))
    fe_log = hosts.log("fe")
    check("participant dem" in fe_log, "the FE's message names the DEM (the coupler's stop passed on)")
    check("no message from the coupler" in hosts.log("dem"), "the DEM's message names the coupler it lost")


def main():
    bin_dir, case, work = sys.argv[1:4]
    if shutil.which("ip") is None:
        print("SKIP: needs the ip tool (iproute2)")
        sys.exit(SKIP)
    probe = ip("netns", "add", SWITCH, check_status=False)
    if probe.returncode != 0:
        print("SKIP: network namespaces are not available here (needs root): ip netns add: " + probe.stderr.strip())
        sys.exit(SKIP)
    ip("netns", "del", SWITCH, check_status=False)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    local_out, resolved_case, stage = local_reference(bin_dir, os.path.abspath(case), work)
    reference = fe_results(local_out)
    try:
        make_network()
        run_seconds = run_across_hosts(bin_dir, secured_case(bin_dir, resolved_case, work), stage, work, reference)
        if run_seconds > 0:
            cut_dem_link(bin_dir, resolved_case, stage, work, run_seconds)
    finally:
        remove_network()
    left = [ns for ns in ip("netns", "list").stdout.split() if ns.startswith(PREFIX)]
    check(not left, "the namespaces are removed (left: %s)" % left)
    if failures:
        sys.exit("%d check(s) failed" % len(failures))
    print("all checks passed")


if __name__ == "__main__":
    main()
