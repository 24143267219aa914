#!/usr/bin/env python3
"""Checks that the sample size and the loading rate do not change the peak
friction angle of the triaxial case by more than 1 deg (issue: "the sample
size and loading rate are shown not to change the peak friction angle by
more than 1 deg").

Runs the case (`fdcosim run CASE --set ...`) for every seed at two sample
sizes and two axial strain rates, each run only as far as
--final-axial-strain (the peak comes at 3-5 % strain; the runs are
deterministic at a fixed thread count, so a shorter run has the same peak as
the full one as long as the peak is inside it, which is checked), then
prints one row per run and, per size and rate, the mean peak friction angle
over the seeds with its spread (sample standard deviation and range), and
the two effects:

  size: mean(large) - mean(small) at each rate, with the standard error of
        that difference (the seeds are different packings: a DEM packing is
        chaotic, so one seed at two sizes says little);
  rate: per seed, the slow run minus the fast run on the same sample (the
        rate does not enter the preparation, so both shear the same packing),
        mean +- standard deviation over the seeds.

Usage:
  tools/triaxial_size_rate.py [CASE] [--seeds 1,2,3,4] [--sizes 3000,6000]
      [--rates 0.5,0.25] [--final-axial-strain 0.08] [--jobs 2]
      [--fdcosim build/bin/fdcosim] [--out results/triaxial_size_rate] [--fresh]

A run whose summary.json is already in its folder (DIR/n<size>_rate<rate>_seed<seed>)
with the same settings is reused unless --fresh. Runs under `nice -n 10`.
"""
import argparse
import concurrent.futures
import json
import math
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def numbers(text, kind):
    try:
        values = [kind(v) for v in text.split(",") if v]
    except ValueError:
        raise SystemExit(f"triaxial_size_rate: '{text}' is not a comma-separated list of {kind.__name__}s")
    if not values:
        raise SystemExit(f"triaxial_size_rate: '{text}': expected at least one value")
    return values


def run_one(args, size, rate, seed):
    folder = os.path.join(args.out, f"n{size}_rate{rate:g}_seed{seed}")
    settings = {"particles": size, "axial_strain_rate": rate, "seed": seed,
                "final_axial_strain": args.final_axial_strain}
    summary_file = os.path.join(folder, "summary.json")
    stamp_file = os.path.join(folder, "size_rate_settings.json")
    if not args.fresh and os.path.exists(summary_file) and os.path.exists(stamp_file):
        with open(stamp_file) as f:
            if json.load(f) == {**settings, "case": os.path.abspath(args.case)}:
                with open(summary_file) as g:
                    return size, rate, seed, json.load(g), "reused"
    os.makedirs(folder, exist_ok=True)
    command = ["nice", "-n", "10", args.fdcosim, "run", args.case, "--out", folder,
               "--set", "dem.threads=1"]
    for key, value in settings.items():
        section = "packing" if key == "seed" else "triaxial"
        command += ["--set", f"dem.{section}.{key}={value}"]
    start = time.time()
    with open(os.path.join(folder, "run.log"), "w") as log:
        result = subprocess.run(command, stdout=log, stderr=subprocess.STDOUT)
    if result.returncode != 0:
        raise SystemExit(f"triaxial_size_rate: {' '.join(command)} failed (exit {result.returncode}); "
                         f"see {folder}/run.log")
    with open(summary_file) as f:
        summary = json.load(f)
    with open(stamp_file, "w") as f:
        json.dump({**settings, "case": os.path.abspath(args.case)}, f)
    return size, rate, seed, summary, f"{time.time() - start:.0f} s"


def spread(values):
    mean = statistics.mean(values)
    sd = statistics.stdev(values) if len(values) > 1 else float("nan")
    return mean, sd, min(values), max(values)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("case", nargs="?", default=os.path.join(ROOT, "cases", "triaxial_frs"))
    parser.add_argument("--seeds", default="1,2,3,4")
    parser.add_argument("--sizes", default="3000,6000")
    parser.add_argument("--rates", default="0.5,0.25")
    parser.add_argument("--final-axial-strain", type=float, default=0.08)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--fdcosim", default=os.path.join(ROOT, "build", "bin", "fdcosim"))
    parser.add_argument("--out", default=os.path.join("results", "triaxial_size_rate"))
    parser.add_argument("--fresh", action="store_true", help="redo runs already in --out")
    args = parser.parse_args()
    seeds, sizes, rates = numbers(args.seeds, int), numbers(args.sizes, int), numbers(args.rates, float)
    if len(sizes) != 2 or len(rates) != 2:
        raise SystemExit("triaxial_size_rate: --sizes and --rates take two values each "
                         f"(got {args.sizes!r}, {args.rates!r})")
    if not 0.0 < args.final_axial_strain <= 0.5:
        raise SystemExit(f"triaxial_size_rate: --final-axial-strain {args.final_axial_strain}: "
                         "expected a strain in (0, 0.5]")
    if args.jobs < 1:
        raise SystemExit(f"triaxial_size_rate: --jobs {args.jobs}: expected at least 1")
    if not os.access(args.fdcosim, os.X_OK):
        raise SystemExit(f"triaxial_size_rate: --fdcosim {args.fdcosim}: not an executable (build it first)")

    start = time.time()
    jobs = [(n, r, s) for n in sizes for r in rates for s in seeds]
    # the large, slow runs first, so that the last ones to finish are short
    jobs.sort(key=lambda j: -j[0] / j[1])
    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for size, rate, seed, summary, how in pool.map(lambda j: run_one(args, *j), jobs):
            results[(size, rate, seed)] = summary
            print(f"  done n={size} rate={rate:g} seed={seed}: phi_peak "
                  f"{summary['peak_friction_angle_deg']:.2f} deg ({how})", file=sys.stderr, flush=True)

    print(f"Peak friction angle of {args.case}, runs to {100 * args.final_axial_strain:g} % axial strain")
    print()
    print("| particles | rate (1/s) | seed | interior porosity | phi_peak (deg) | at strain | E (MPa) | wall time (s) |")
    print("|---|---|---|---|---|---|---|---|")
    late = []
    for (size, rate, seed) in sorted(results, key=lambda k: (k[0], -k[1], k[2])):
        s = results[(size, rate, seed)]
        print(f"| {s['n_particles']} | {rate:g} | {seed} | {s['interior_porosity_before_shear']:.4f} | "
              f"{s['peak_friction_angle_deg']:.2f} | {100 * s['axial_strain_at_peak']:.1f} % | "
              f"{s['youngs_modulus_Pa'] / 1e6:.1f} | {s['wall_time_s']:.0f} |")
        if s["axial_strain_at_peak"] > 0.9 * args.final_axial_strain:
            late.append((size, rate, seed))
    print()
    print("| particles | rate (1/s) | seeds | phi_peak mean | sd | range |")
    print("|---|---|---|---|---|---|")
    stats = {}
    for size in sizes:
        for rate in rates:
            values = [results[(size, rate, s)]["peak_friction_angle_deg"] for s in seeds]
            stats[(size, rate)] = spread(values)
            mean, sd, lo, hi = stats[(size, rate)]
            print(f"| {size} | {rate:g} | {len(values)} | {mean:.2f} | {sd:.2f} | {lo:.2f}-{hi:.2f} |")
    print()
    worst = 0.0
    for rate in rates:
        (m1, sd1, _, _), (m2, sd2, _, _) = stats[(sizes[0], rate)], stats[(sizes[1], rate)]
        se = math.sqrt((sd1 ** 2 + sd2 ** 2) / len(seeds)) if len(seeds) > 1 else float("nan")
        worst = max(worst, abs(m2 - m1))
        print(f"size effect at rate {rate:g}: mean({sizes[1]}) - mean({sizes[0]}) = {m2 - m1:+.2f} deg "
              f"(standard error {se:.2f} deg)")
    for size in sizes:
        diffs = [results[(size, rates[1], s)]["peak_friction_angle_deg"] -
                 results[(size, rates[0], s)]["peak_friction_angle_deg"] for s in seeds]
        mean, sd, lo, hi = spread(diffs)
        worst = max(worst, abs(mean))
        print(f"rate effect at {size} particles: phi(rate {rates[1]:g}) - phi(rate {rates[0]:g}), same sample, "
              f"mean {mean:+.2f} deg, sd {sd:.2f}, range {lo:+.2f} to {hi:+.2f} over {len(seeds)} seeds")
    print(f"largest effect in the means: {worst:.2f} deg ({'within' if worst <= 1.0 else 'beyond'} 1 deg)")
    if late:
        print(f"warning: the peak is at the end of the run for {late}: raise --final-axial-strain")
    print(f"{len(jobs)} runs, {time.time() - start:.0f} s")


if __name__ == "__main__":
    main()
