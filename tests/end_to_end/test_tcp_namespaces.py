#!/usr/bin/env python3
"""The tiny pull-out (tests/end_to_end/pullout_tiny.toml) with the coupler,
the FE and the DEM on three hosts: three network namespaces, each joined by
a veth pair to a bridge in a fourth (the switch), addresses 10.77.0.1-3.
Real executables only, over tcp://10.77.0.1:PORT. An fdcosim-agent runs in
the FE's and in the DEM's namespace; the whole run is one command in the
coupler's namespace:

    fdcosim run CASE --set 'placement.fe="agent://10.77.0.2:7100"'
                     --set 'placement.dem="agent://10.77.0.3:7100"'
                     --set coupling.endpoint=tcp://10.77.0.1:PORT

1. That run, secured with CurveZMQ (keys from fdcosim-coupler --keygen,
   [coupling.security] curve = true; the agents' links too), with its packing stage made on the
   DEM's host (a stage cache of its own), gives bitwise the results of the
   same case run locally over ipc by the launcher (same build, same thread
   count; the link carries the same numbers whatever the transport or the
   encryption, so nothing may differ): the FE's pull-force series (fe.h5
   series/pull_force), its fe_summary.json but for wall-clock entries, and
   the DEM's dem_interface.csv, all in the run's results folder; the
   coupler refused nobody.
2. The DEM host's link is cut mid-run (ip link set VETH down on the
   switch's side): the launcher must stop, non-zero, naming the
   participant the coupler lost and the host whose agent fell silent,
   within STOP_BOUND seconds of the cut; the DEM on the cut-off host stops
   on its own (no message from the coupler); no process of the run may be
   left running. The bound: the agent link counts a host lost after 5 s of
   silence, ZeroMQ's heartbeat drops a silent peer after 3 s
   (heartbeat_timeout, coupler.cpp and participant_link.cpp), the
   [coupling] timeout (5 s) stops a solver that hears nothing, and the
   launcher gives the others 5 s to stop before SIGTERM: 10 s plus 2 s for
   the processes to write their output and exit.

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
AGENT_PORT = 7100
AGENT_SILENCE = 5.0      # s, agent_wire.hpp agent_silence_limit
LAUNCHER_GRACE = 5.0     # s, supervisor.cpp grace_after_failure
STOP_BOUND = max(AGENT_SILENCE, HEARTBEAT_TIMEOUT) + LAUNCHER_GRACE + 2.0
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


def processes_of(out):
    """Programs of the live processes whose command line names `out`."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open("/proc/%s/cmdline" % pid, "rb") as f:
                args = [a.decode(errors="replace") for a in f.read().split(b"\0")]
        except OSError:
            continue
        if out in args and "fdcosim" in os.path.basename(args[0]):
            found.append((int(pid), os.path.basename(args[0])))
    return found


class Agents:
    """An fdcosim-agent in the FE's and in the DEM's namespace, with CurveZMQ:
    each with its solver's secret key, accepting the coupler's public key."""

    def __init__(self, bin_dir, work, keys):
        self.logs = {h: open(os.path.join(work, "agent-%s.log" % h), "w") for h in ("fe", "dem")}
        self.procs = {h: in_namespace(h, [os.path.join(bin_dir, "fdcosim-agent"), "--listen",
                                          "tcp://%s:%d" % (HOSTS[h], AGENT_PORT),
                                          "--secret-key", os.path.join(keys, h + ".secret"),
                                          "--authorized-key", os.path.join(keys, "coupler.public")], self.logs[h])
                      for h in ("fe", "dem")}
        time.sleep(0.3)

    def placement(self):
        return ['placement.%s="agent://%s:%d"' % (h, HOSTS[h], AGENT_PORT) for h in ("fe", "dem")]

    def stop(self):
        for proc in self.procs.values():
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
        for f in self.logs.values():
            f.close()


def launch(bin_dir, case, out, stage_cache, agents, extra=()):
    """The one command, in the coupler's namespace; returns the launcher's process and its log path."""
    os.makedirs(out, exist_ok=True)
    log_path = os.path.join(os.path.dirname(out), os.path.basename(out) + "-launcher.log")
    argv = [os.path.join(bin_dir, "fdcosim"), "run", case, "--out", out, "--stage-cache", stage_cache,
            "--set", "coupling.endpoint=" + ENDPOINT, "--set", "coupling.trace=false"]
    for s in list(agents.placement()) + list(extra):
        argv += ["--set", s]
    log = open(log_path, "w")
    return in_namespace("coupler", argv, log), log_path


def read(path):
    with open(path) as f:
        return f.read()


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


def run_across_hosts(bin_dir, case, work, reference, agents):
    """Returns the run's wall time, s."""
    out = os.path.join(work, "hosts")
    begin = time.monotonic()
    launcher, log_path = launch(bin_dir, case, out, os.path.join(work, "stages-remote"), agents)
    try:
        code = launcher.wait(timeout=300)
    except subprocess.TimeoutExpired:
        launcher.kill()
        code = None
    seconds = time.monotonic() - begin
    log = read(log_path)
    check(code == 0, "the one command ran the case across the namespaces (exit %s)" % code)
    if code != 0:
        print(log[-3000:])
        return 0.0
    check("stage packing: saved in" in log and "dem runs on the host of the agent tcp://%s" % HOSTS["dem"] in log,
          "the packing stage was made on the DEM's host, and the DEM ran there")
    check("fe runs on the host of the agent tcp://%s" % HOSTS["fe"] in log, "the FE ran on its host")
    pull, summary, interface = fe_results(out)
    ref_pull, ref_summary, ref_interface = reference
    check(pull.shape == ref_pull.shape and np.array_equal(pull, ref_pull),
          "the pull-force series over tcp between namespaces equals the local ipc run's bitwise (%d samples)"
          % len(pull))
    check(summary == ref_summary, "fe_summary.json equals the local run's (but for wall-clock entries)")
    check(interface == ref_interface, "dem_interface.csv equals the local run's byte for byte")
    coupler_log = read(os.path.join(out, "logs", "coupler.log"))
    check("CurveZMQ on: 2 authorized client key(s)" in coupler_log, "the coupler ran with CurveZMQ")
    check("refused" not in coupler_log, "the secured coupler refused no connection")
    check(os.path.exists(os.path.join(out, "report.md")), "the report was written on the launching host")
    for host, f in agents.logs.items():
        f.flush()
        check("CurveZMQ on: 1 authorized launcher key(s)" in read(f.name), "the %s's agent ran with CurveZMQ" % host)
    return seconds


def cut_dem_link(bin_dir, case, work, agents):
    out = os.path.join(work, "cut")
    # Five times the simulated time, so that the cut falls well inside the coupled run.
    launcher, log_path = launch(bin_dir, case, out, os.path.join(work, "stages-remote"), agents,
                                ["coupling.end_time=0.2"])
    try:
        end = time.monotonic() + 60.0
        while "@progress" not in read(os.path.join(out, "logs", "coupler.log")) if os.path.exists(
                os.path.join(out, "logs", "coupler.log")) else True:
            if time.monotonic() > end or launcher.poll() is not None:
                break
            time.sleep(0.05)
        time.sleep(1.0)
        running = launcher.poll() is None
        check(running, "the run is going when the link is cut")
        ip("-n", SWITCH, "link", "set", veth("dem"), "down")
        cut = time.monotonic()
        try:
            code = launcher.wait(timeout=STOP_BOUND + 20.0)
        except subprocess.TimeoutExpired:
            code = None
        stopped = time.monotonic() - cut
        # The DEM on the cut-off host stops by itself (no message from the coupler).
        while processes_of(out) and time.monotonic() - cut < STOP_BOUND + 10.0:
            time.sleep(0.05)
        left = processes_of(out)
    finally:
        if launcher.poll() is None:
            launcher.kill()
        for pid, _ in processes_of(out):
            os.kill(pid, 9)
    log = read(log_path)
    print("the launcher stopped %.2f s after the cut (exit %s); every process of the run was gone %.2f s after it"
          % (stopped, code, time.monotonic() - cut if not left else float("nan")))
    check(code not in (None, 0), "the launcher exited non-zero (%s)" % code)
    check(stopped <= STOP_BOUND, "the launcher stopped within %.0f s of the cut (%.2f s)" % (STOP_BOUND, stopped))
    check(not left, "no process of the run is left running (left: %s)" % left)
    check("participant dem" in log, "the launcher's message names the participant lost:\n    " +
          next((l for l in log.splitlines() if "participant dem" in l), "(none)"))
    check("tcp://%s:%d" % (HOSTS["dem"], AGENT_PORT) in log and "host was lost" in log,
          "the launcher's message names the host whose agent fell silent:\n    " +
          next((l for l in log.splitlines() if "host was lost" in l), "(none)"))
    dem_log = read(os.path.join(out, "logs", "dem.log")) if os.path.exists(os.path.join(out, "logs", "dem.log")) else ""
    print("the DEM's last line here: " + (dem_log.strip().splitlines() or ["(none)"])[-1][:200])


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
    agents = None
    try:
        make_network()
        secured = secured_case(bin_dir, resolved_case, work)
        agents = Agents(bin_dir, work, os.path.join(work, "keys"))
        run_seconds = run_across_hosts(bin_dir, secured, work, reference, agents)
        if run_seconds > 0:
            cut_dem_link(bin_dir, secured, work, agents)
    finally:
        if agents:
            agents.stop()
        remove_network()
    left = [ns for ns in ip("netns", "list").stdout.split() if ns.startswith(PREFIX)]
    check(not left, "the namespaces are removed (left: %s)" % left)
    if failures:
        sys.exit("%d check(s) failed" % len(failures))
    print("all checks passed")


if __name__ == "__main__":
    main()
