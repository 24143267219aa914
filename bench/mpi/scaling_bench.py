#!/usr/bin/env python3
"""Strong and weak scaling of fdcosim-dem's MPI domain decomposition on the
anchor scene (bench/anchor), with the physics checked against the plain run.

Runs `fdcosim-dem --bench PACKING --steps N --warmup W --threads T`, plainly
or under `mpirun -np R`, in these configurations (one OpenMP thread per rank):

  strong scaling, the 100k box (packing_100k: 2.5 x 0.5 x 0.467 m)
    plain, 1 thread        the reference of every ratio and of the physics
    plain, 2 threads       the OpenMP path on both cores, for comparison
    mpirun -np 1           the distributed code path on one rank
    mpirun -np 2           two slabs along x
  weak scaling, the same grains per rank: boxes of whole 20k tiles
    (packing_20k tiled along x, as packing_100k was made, so that every
    tile seam is a plane the grains had settled against)
    plain, 1 thread        on TILES tiles (physics reference)
    mpirun -np 1           on TILES tiles
    plain, 1 thread        on 2 x TILES tiles (physics reference)
    mpirun -np 2           on 2 x TILES tiles

Each configuration runs K times; the repeats go round the configurations
(A B C D ... A B C D ...) so that a drift of the machine's speed touches
all of them alike. Prints medians and ratios, the halo traffic per step and
rank of the distributed runs, and checks the physics (check_physics: the
1-rank path prints the plain run's contacts_end and floor_force to the last
digit, 2 ranks within 10 times what 2 OpenMP threads change): exit status 1
and a list of the differences otherwise.
Writes DIR/scaling.json (every run's printed fields, the packings' boxes and
radii: the input of network_model.py) and DIR/scaling.csv (one row per
configuration).

usage: scaling_bench.py BIN_DIR [--steps N] [--warmup N] [--repeats K] [--out DIR]
                        [--weak-tiles-per-rank TILES] [--mpirun MPIRUN] [--bind-to none|core]
                        [--wait-policy passive|active]
"""
import argparse
import csv
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "dem"))
import compare_with_yade as dem_bench  # noqa: E402  (fields, run, unpack, tile; run() uses its ENV)

GRAINS_PER_TILE = 20000
MPI_PATH_TARGET = 0.95  # the 1-rank MPI path keeps at least this share of the plain path's speed


def positive_int(name):
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            value = 0
        if value < 1:
            raise argparse.ArgumentTypeError("%s %s: expected a whole number >= 1" % (name, text))
        return value
    return parse


def read_packing_geometry(path):
    """The box of the first line (`# box X0 Y0 Z0 X1 Y1 Z1 ...`), the count and the radii's range."""
    with open(path) as fh:
        head = fh.readline().split()
        if len(head) < 8 or head[0] != "#" or head[1] != "box":
            sys.exit("%s: first line %r: expected '# box X0 Y0 Z0 X1 Y1 Z1 ...'" % (path, " ".join(head)))
        box = [float(v) for v in head[2:8]]
        n, r_min, r_max = 0, float("inf"), 0.0
        for line in fh:
            if not line.strip() or line.startswith("#"):
                continue
            r = float(line.rsplit(",", 1)[1])
            n += 1
            r_min, r_max = min(r_min, r), max(r_max, r)
    # the scene's Verlet skin: SimulationSettings' default, 0.1 x the smallest radius
    skin = 0.1 * r_min
    return {"box": box, "particles": n, "r_min": r_min, "r_max": r_max, "skin": skin,
            "reach": 2.0 * r_max + skin}


def source_commit():
    """The commit of the checkout this script is in, or None outside a git checkout."""
    out = subprocess.run(["git", "-C", HERE, "rev-parse", "--short", "HEAD"], stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, text=True)
    return out.stdout.strip() if out.returncode == 0 else None


def usable_cores():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


class Configuration:
    def __init__(self, name, group, packing, ranks, threads, mpi, reference=None):
        self.name, self.group, self.packing = name, group, packing
        self.ranks, self.threads, self.mpi = ranks, threads, mpi
        self.reference = reference  # the plain configuration whose physics this one must print
        self.runs = []

    def command(self, binary, packing_path, args, cores):
        bench = [binary, "--bench", packing_path, "--steps", str(args.steps), "--warmup", str(args.warmup),
                 "--threads", str(self.threads)]
        if not self.mpi:
            return bench
        launcher = [args.mpirun, "-np", str(self.ranks), "--bind-to", args.bind_to]
        if self.ranks > cores:
            launcher.append("--oversubscribe")
        return launcher + bench

    def median(self, key):
        return statistics.median(float(r[key]) for r in self.runs)

    def spread(self, key):
        values = [float(r[key]) for r in self.runs]
        return min(values), max(values)


def bench_line(output, command, ranks):
    lines = [line for line in output.splitlines() if line.startswith("fdcosim-dem ranks=")]
    if len(lines) != 1:
        sys.exit("%s\nprinted %d result lines (expected 1: one per job); a build without MPI "
                 "(FDCOSIM_MPI off) runs each rank as its own plain run:\n%s"
                 % (" ".join(command), len(lines), output))
    values = dem_bench.fields(lines[0])
    if int(values["ranks"]) != ranks:
        sys.exit("%s\nprinted ranks=%s, expected %d: is fdcosim-dem built with MPI (FDCOSIM_MPI)?"
                 % (" ".join(command), values["ranks"], ranks))
    return values


def check_physics(configurations):
    """The distributed path on one rank prints the plain run's contacts_end and
    floor_force to the last digit (the same arithmetic). On several ranks each
    grain's forces are summed in another order, and a moving bed amplifies
    round-off as any change of that order does: each figure must then lie
    within 10 times the plain run's own difference between 2 OpenMP threads
    and 1 on the 100k box (relative; at least the printed precision, 1e-4)."""
    by_name = {c.name: c for c in configurations}
    one, two = by_name["plain_1t"].runs[0], by_name["plain_2t"].runs[0]
    yardstick = {k: abs(float(two[k]) - float(one[k])) / abs(float(one[k])) for k in ("contacts_end", "floor_force")}
    mismatches = []
    for c in configurations:
        reference = by_name[c.reference] if c.reference else c  # plain repeats agree among themselves
        expected = reference.runs[0]
        for k, run in enumerate(c.runs):
            if run["particles"] != expected["particles"]:
                mismatches.append("%s run %d: %s particles, %s printed %s"
                                  % (c.name, k + 1, run["particles"], reference.name, expected["particles"]))
            for key in ("contacts_end", "floor_force"):
                if c.ranks == 1 or not c.mpi:
                    ok = run[key] == expected[key]
                else:
                    relative = abs(float(run[key]) - float(expected[key])) / abs(float(expected[key]))
                    ok = relative <= max(10.0 * yardstick[key], 1e-4)
                if not ok:
                    mismatches.append("%s run %d: %s=%s, %s run 1 printed %s"
                                      % (c.name, k + 1, key, run[key], reference.name, expected[key]))
    return mismatches, yardstick


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bin_dir", help="the folder holding fdcosim-dem (build/bin)")
    parser.add_argument("--steps", type=positive_int("--steps"), default=1000, help="timed steps (default 1000)")
    parser.add_argument("--warmup", type=int, default=200, help="steps before the timing (default 200)")
    parser.add_argument("--repeats", type=positive_int("--repeats"), default=3,
                        help="runs of each configuration (default 3); the tables show medians")
    parser.add_argument("--out", default=".", help="folder for scaling.json and scaling.csv (default: .)")
    parser.add_argument("--weak-tiles-per-rank", type=positive_int("--weak-tiles-per-rank"), default=2,
                        help="20k tiles per rank of the weak scaling (default 2: 40 000 grains per rank)")
    parser.add_argument("--mpirun", default="mpirun", help="the MPI launcher (default: mpirun on PATH)")
    parser.add_argument("--bind-to", default="none", choices=["none", "core"],
                        help="mpirun's --bind-to (default none: the plain runs are not bound either)")
    parser.add_argument("--wait-policy", default="passive", choices=["passive", "active"],
                        help="OMP_WAIT_POLICY (default passive, as bench/dem: spinning threads starve "
                             "their partners on a shared machine)")
    args = parser.parse_args()
    if args.warmup < 0:
        sys.exit("--warmup %d: expected a whole number >= 0" % args.warmup)
    binary = os.path.join(args.bin_dir, "fdcosim-dem")
    if not os.access(binary, os.X_OK):
        sys.exit("BIN_DIR %s: no executable fdcosim-dem in it (build the target fdcosim-dem)" % args.bin_dir)
    if shutil.which(args.mpirun) is None:
        sys.exit("--mpirun %s: not found on PATH (Open MPI: apt-get install openmpi-bin)" % args.mpirun)
    dem_bench.ENV["OMP_WAIT_POLICY"] = args.wait_policy
    if os.geteuid() == 0:  # Open MPI refuses to start as root unless told
        dem_bench.ENV.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    cores = usable_cores()
    started = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
    load_start = os.getloadavg()[0]
    tiles = args.weak_tiles_per_rank
    weak_1, weak_2 = "%dk" % (tiles * 20), "%dk" % (2 * tiles * 20)
    configurations = [
        Configuration("plain_1t", "strong", "100k", 1, 1, False),
        Configuration("plain_2t", "strong", "100k", 1, 2, False),
        Configuration("mpi_1r", "strong", "100k", 1, 1, True, "plain_1t"),
        Configuration("mpi_2r", "strong", "100k", 2, 1, True, "plain_1t"),
        Configuration("weak_plain_1t", "weak", weak_1, 1, 1, False),
        Configuration("weak_mpi_1r", "weak", weak_1, 1, 1, True, "weak_plain_1t"),
        Configuration("weak2_plain_1t", "weak", weak_2, 1, 1, False),
        Configuration("weak_mpi_2r", "weak", weak_2, 2, 1, True, "weak2_plain_1t"),
    ]
    folder = tempfile.mkdtemp(prefix="fdcosim-mpi-bench-")
    try:
        p20 = dem_bench.unpack("packing_20k.csv", folder)
        paths = {"100k": dem_bench.unpack("packing_100k.csv", folder),
                 weak_1: dem_bench.tile(p20, tiles, os.path.join(folder, "packing_%s.csv" % weak_1)),
                 weak_2: dem_bench.tile(p20, 2 * tiles, os.path.join(folder, "packing_%s.csv" % weak_2))}
        made = {"100k": "bench/anchor/packing_100k.csv.gz",
                weak_1: "bench/anchor/packing_20k.csv.gz tiled %dx along x" % tiles,
                weak_2: "bench/anchor/packing_20k.csv.gz tiled %dx along x" % (2 * tiles)}
        packings = {}
        for key, path in paths.items():
            packings[key] = read_packing_geometry(path)
            packings[key]["made"] = made[key]
        for repeat in range(args.repeats):
            for c in configurations:
                command = c.command(binary, paths[c.packing], args, cores)
                c.runs.append(bench_line(dem_bench.run(command), command, c.ranks))
                print("done: %s (run %d of %d)" % (c.name, repeat + 1, args.repeats), file=sys.stderr)
    finally:
        shutil.rmtree(folder, ignore_errors=True)

    load_end = os.getloadavg()[0]
    by_name = {c.name: c for c in configurations}
    rate = {c.name: c.median("particle_steps_per_s") for c in configurations}
    plain_on = {c.packing: c.name for c in configurations if not c.mpi and c.threads == 1}
    ratios = {
        "mpi_1rank_path_over_plain": rate["mpi_1r"] / rate["plain_1t"],
        "weak_mpi_1rank_path_over_plain": rate["weak_mpi_1r"] / rate["weak_plain_1t"],
        "strong_speedup_2ranks": rate["mpi_2r"] / rate["plain_1t"],
        "strong_efficiency_2ranks": rate["mpi_2r"] / (2 * rate["plain_1t"]),
        "openmp_speedup_2threads": rate["plain_2t"] / rate["plain_1t"],
        "ranks2_over_threads2": rate["mpi_2r"] / rate["plain_2t"],
        # the same grains per rank: the per-rank throughput of 2 ranks over 1 rank's
        "weak_efficiency_2ranks": (rate["weak_mpi_2r"] / 2) / rate["weak_mpi_1r"],
    }
    mismatches, yardstick = check_physics(configurations)

    print("\nfdcosim-dem MPI scaling, anchor scene (bench/anchor), %d timed steps after %d warm-up steps, "
          "%d runs each (medians; min-max), %d usable cores, OMP_WAIT_POLICY=%s, mpirun --bind-to %s"
          % (args.steps, args.warmup, args.repeats, cores, args.wait_policy, args.bind_to))
    print("started %s at commit %s, load average %.2f at the start, %.2f at the end"
          % (started, source_commit() or "(not a git checkout)", load_start, load_end))
    if any(c.ranks * c.threads > cores for c in configurations):
        print("NOTE: some configurations use more cores than this process may run on: their speed is not a "
              "scaling figure")
    header = "%-15s %-6s %-5s %-2s %-2s %9s %11s %23s %9s %8s" % (
        "configuration", "group", "box", "R", "T", "grains/R", "p-st/s", "(min - max)", "CPU ns", "vs 1t")
    print(header)
    for c in configurations:
        n = float(c.runs[0]["particles"])
        low, high = c.spread("particle_steps_per_s")
        cpu_ns = 1e9 * c.median("cpu_seconds") / (n * args.steps)
        base = rate[plain_on[c.packing]]
        print("%-15s %-6s %-5s %-2d %-2d %9.0f %11.4e %11.4e - %-9.4e %9.1f %8.3f" % (
            c.name, c.group, c.packing, c.ranks, c.threads, n / c.ranks, rate[c.name], low, high, cpu_ns,
            rate[c.name] / base))
    print("\nratios of the medians:")
    print("  1-rank MPI path / plain, 1 thread (100k): %.3f  (target >= %.2f: %s)" % (
        ratios["mpi_1rank_path_over_plain"], MPI_PATH_TARGET,
        "met" if ratios["mpi_1rank_path_over_plain"] >= MPI_PATH_TARGET else "NOT met"))
    print("  1-rank MPI path / plain, 1 thread (%s): %.3f" % (weak_1, ratios["weak_mpi_1rank_path_over_plain"]))
    print("  strong, 2 ranks / plain 1 thread (100k): speedup %.3f, efficiency %.3f" % (
        ratios["strong_speedup_2ranks"], ratios["strong_efficiency_2ranks"]))
    print("  OpenMP, 2 threads / 1 thread (100k):     speedup %.3f" % ratios["openmp_speedup_2threads"])
    print("  2 ranks / 2 threads (100k):               %.3f" % ratios["ranks2_over_threads2"])
    print("  weak, %d grains per rank: per-rank speed of 2 ranks (%s) / 1 rank (%s): efficiency %.3f" % (
        tiles * GRAINS_PER_TILE, weak_2, weak_1, ratios["weak_efficiency_2ranks"]))
    print("\nhalo traffic of the distributed runs, per rank and step (the ghosts' motion, 9 doubles a ghost), "
          "rebuilds averaged over the timed steps:")
    print("  %-12s %-5s %-2s %14s %12s %8s %14s %9s %9s" % ("configuration", "box", "R", "halo B/step", "msgs/step",
                                                        "ghosts", "rebuild B/step", "rebuilds", "imbalance"))
    for c in configurations:
        if not c.mpi:
            continue
        r = c.runs[0]
        print("  %-12s %-5s %-2d %14s %12s %8s %14s %9s %9s" % (
            c.name, c.packing, c.ranks, r["halo_bytes_per_step"], r["halo_messages_per_step"], r["ghosts"],
            r["rebuild_bytes_per_step"], r["rebuilds"], r["imbalance"]))
    print("\nphysics of every distributed run against the plain run on the same box (printed digits; "
          "round-off yardstick, plain 2 threads against 1 on the 100k box: contacts_end %.2e, floor_force %.2e "
          "relative):" % (yardstick["contacts_end"], yardstick["floor_force"]))
    for c in configurations:
        if c.reference:
            ref = by_name[c.reference].runs[0]
            same = all(run[k] == ref[k] for run in c.runs for k in ("contacts_end", "floor_force"))
            rel = [abs(float(c.runs[0][k]) - float(ref[k])) / abs(float(ref[k])) for k in ("contacts_end", "floor_force")]
            print("  %-12s contacts_end %s, floor_force %s N  | %s: %s, %s N  %s" % (
                c.name, c.runs[0]["contacts_end"], c.runs[0]["floor_force"], c.reference, ref["contacts_end"],
                ref["floor_force"], "equal" if same else "differ by %.2e, %.2e" % tuple(rel)))

    os.makedirs(args.out, exist_ok=True)
    result = {
        "settings": {"steps": args.steps, "warmup": args.warmup, "repeats": args.repeats, "cores": cores,
                     "wait_policy": args.wait_policy, "bind_to": args.bind_to,
                     "weak_tiles_per_rank": tiles, "started": started, "commit": source_commit(),
                     "load_average_start": load_start, "load_average_end": load_end},
        "packings": packings,
        "configurations": [{"name": c.name, "group": c.group, "packing": c.packing, "ranks": c.ranks,
                            "threads": c.threads, "mpirun": c.mpi, "reference": c.reference,
                            "median_particle_steps_per_s": rate[c.name],
                            "median_seconds": c.median("seconds"), "median_cpu_seconds": c.median("cpu_seconds"),
                            "runs": c.runs} for c in configurations],
        "ratios": ratios,
        "physics_check": {"passed": not mismatches, "mismatches": mismatches, "round_off_yardstick": yardstick},
    }
    json_path, csv_path = os.path.join(args.out, "scaling.json"), os.path.join(args.out, "scaling.csv")
    with open(json_path, "w") as fh:
        json.dump(result, fh, indent=1)
    columns = ["name", "group", "packing", "particles", "ranks", "threads", "median_particle_steps_per_s",
               "min_particle_steps_per_s", "max_particle_steps_per_s", "median_seconds", "median_cpu_seconds",
               "halo_bytes_per_step", "halo_messages_per_step", "ghosts", "rebuild_bytes_per_step", "imbalance",
               "contacts_end", "floor_force"]
    with open(csv_path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(columns)
        for c in configurations:
            r = c.runs[0]
            low, high = c.spread("particle_steps_per_s")
            writer.writerow([c.name, c.group, c.packing, r["particles"], c.ranks, c.threads, rate[c.name], low, high,
                             c.median("seconds"), c.median("cpu_seconds"), r["halo_bytes_per_step"],
                             r["halo_messages_per_step"], r["ghosts"], r["rebuild_bytes_per_step"], r["imbalance"],
                             r["contacts_end"], r["floor_force"]])
    print("\nwritten: %s, %s" % (json_path, csv_path))
    if mismatches:
        print("\nPHYSICS CHECK FAILED: a distributed run differs from the plain run:", file=sys.stderr)
        for m in mismatches:
            print("  " + m, file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
