#!/usr/bin/env python3
"""The report of a pull-out case run over several packings ([ensemble],
coupler/include/fdcosim/launcher/ensemble.hpp): the mean of the runs'
headline numbers with their spread and the standard error of the mean, each
run's numbers, and the force and strain curves of every run with their mean.

usage: ensemble_report.py RESULTS [--case-name NAME] [--wall-time SECONDS]

RESULTS holds ensemble.json (written by fdcosim run: the seeds and the run
folders) and one folder per seed, each with the pull-out report of its run
(summary.json, fe.h5: tools/pullout_report.py). Writes into RESULTS:
summary.json (the means under the runs' own keys, so that a study or a
calibration reads an ensemble as it reads one run; the statistics under
"ensemble"), report.md and plots/force_displacement.png, plots/strain.png.

The spread follows the studies' convention (study_analysis.mean_spread:
half the range of 2 runs, the sample standard deviation of 3 or more); the
standard error of the mean is s / sqrt(n), s the sample standard deviation.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import paper_reference as paper  # noqa: E402
import pullout_report  # noqa: E402
import study  # noqa: E402
import study_analysis as analysis  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


class EnsembleError(Exception):
    pass


def read_json(path, what):
    try:
        with open(path) as fh:
            return json.load(fh)
    except FileNotFoundError:
        raise EnsembleError("%s: no %s (%s)" % (path, what, "was the run completed?"))
    except json.JSONDecodeError as error:
        raise EnsembleError("%s: %s is not JSON: %s" % (path, what, error))


def load_runs(results):
    """The ensemble's record and, per seed, its folder, summary and curves."""
    record = read_json(os.path.join(results, "ensemble.json"), "ensemble record (written by fdcosim run)")
    runs = []
    for seed, folder in zip(record["seeds"], record["runs"]):
        path = os.path.join(results, folder)
        summary = read_json(os.path.join(path, "summary.json"), "pull-out summary of seed %d" % seed)
        series = pullout_report.load_run(path)[0]
        runs.append({"seed": seed, "folder": folder, "summary": summary, "headline": study.headline_of(summary),
                     "series": series})
    if not runs:
        raise EnsembleError("%s: the ensemble has no runs" % os.path.join(results, "ensemble.json"))
    return record, runs


def statistics(values):
    """mean, spread (the studies' rule), standard error of the mean, n."""
    mean, spread, n = analysis.mean_spread(values)
    finite = [v for v in values if v is not None and math.isfinite(v)]
    standard_error = float(np.std(finite, ddof=1) / math.sqrt(n)) if n >= 2 else float("nan")
    return {"mean": mean, "spread": spread, "standard_error": standard_error, "n": n,
            "relative_spread": spread / abs(mean) if n and mean else float("nan"),
            "relative_standard_error": standard_error / abs(mean) if n and mean else float("nan")}


def mean_curves(runs, column):
    """The runs' `column` against the leading-end displacement on a common
    grid (the pull branch of each, study_analysis), with the mean and spread."""
    branches = [analysis.pull_branch(r["series"]["displacement"], r["series"][column]) for r in runs]
    grid = analysis.common_grid(branches)
    on_grid = [analysis.on_grid(b, grid) for b in branches]
    mean, spread = analysis.curves_mean_spread(on_grid)
    return grid, on_grid, mean, spread


def plot_ensemble(runs, column, scale, ylabel, paper_point, measured_point, out):
    grid, curves, mean, spread = mean_curves(runs, column)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for k, curve in enumerate(curves):
        ax.plot(grid * 1e3, curve * scale, color="0.6", linewidth=0.8, label="each packing" if k == 0 else None)
    ax.fill_between(grid * 1e3, (mean - spread) * scale, (mean + spread) * scale, color="C0", alpha=0.2,
                    label="mean ± spread")
    ax.plot(grid * 1e3, mean * scale, color="C0", linewidth=2, label="mean of %d packings" % len(runs))
    ax.plot([paper_point[0] * 1e3], [paper_point[1] * scale], "s", label="paper FE-DE peak (Fig. 8)")
    ax.plot([measured_point[0] * 1e3], [measured_point[1] * scale], "o", label="measured peak (Fig. 8)")
    ax.set_xlabel("leading-end displacement (mm)")
    ax.set_ylabel(ylabel)
    pullout_report.finish(fig, [ax], out, legend_size=8)


def summarise(results, case_name, wall_time):
    record, runs = load_runs(results)
    keys = study.headline_keys([{"records": runs}])
    stats = {k: statistics([r["headline"].get(k) for r in runs]) for k in keys}
    first = runs[0]["summary"]
    summary = {"case": case_name or record.get("case"),
               "wall_time_s": wall_time if wall_time is not None else record.get("wall_s")}
    # The means under the runs' own keys: what a study or a calibration reads.
    for k in ("peak_pull_force_N", "leading_end_displacement_at_peak_m", "leading_end_strain_at_peak"):
        if k in stats:
            summary[k] = stats[k]["mean"]
    if "front_mid_strain_ratio" in stats:
        summary["front_to_mid_strain"] = {"ratio": stats["front_mid_strain_ratio"]["mean"]}
    pressures = {}
    for zone, values in (first.get("initial_pressures_Pa") or {}).items():
        pressures[zone] = {loc: stats["initial_pressure_%s_%s_Pa" % (zone, loc)]["mean"] for loc in values
                           if "initial_pressure_%s_%s_Pa" % (zone, loc) in stats}
    if pressures:
        summary["initial_pressures_Pa"] = pressures
    normal = {w: stats["pipe_normal_force_%s_N" % w]["mean"] for w in ("pull_start", "at_peak")
              if "pipe_normal_force_%s_N" % w in stats}
    if normal:
        summary["normal_force_on_pipe_N"] = normal
    for k in ("pipe_material", "asce_eq15_force_per_length_N_per_m"):
        if k in first:
            summary[k] = first[k]
    summary["expected_error"] = first.get("expected_error")
    summary["ensemble"] = {
        "seed_key": record.get("seed_key", "dem.packing.seed"), "seeds": record["seeds"], "runs": record["runs"],
        "spread": analysis.spread_kind(len(runs)),
        "standard_error": "s / sqrt(n), s the sample standard deviation",
        "statistics": stats,
        "per_seed": [{"seed": r["seed"], "folder": r["folder"], "wall_time_s": r["summary"].get("wall_time_s"),
                      **r["headline"]} for r in runs],
    }
    return summary, runs


def report_lines(summary, runs):
    s = summary["ensemble"]["statistics"]
    n = len(runs)
    lines = ["# Pull-out report: %s, the mean of %d packings" % (summary["case"], n), "",
             "Pipe material: %s. Wall time %.0f s for the %d runs, packings included. Seeds %s (`%s`); each run's "
             "own report is in its folder." % (
                 summary.get("pipe_material", "?"), summary.get("wall_time_s") or float("nan"), n,
                 ", ".join(str(r["seed"]) for r in runs), summary["ensemble"]["seed_key"]), "",
             "| quantity | paper (FE-DE) | measured | fdcosim: mean | spread | standard error of the mean |"
             " vs measured |", "|---|---|---|---|---|---|---|"]

    def row(label, key, scale, fmt, paper_value, measured_value):
        if key not in s:
            return
        st = s[key]
        vs = "%+.0f %%" % (100.0 * (st["mean"] / measured_value - 1.0)) if measured_value else ""
        lines.append(("| %s | " + fmt + " | " + fmt + " | " + fmt + " | ± " + fmt + " (%.1f %%) | ± " + fmt +
                      " (%.1f %%) | %s |") % (
            label, paper_value * scale, measured_value * scale, st["mean"] * scale, st["spread"] * scale,
            100.0 * st["relative_spread"], st["standard_error"] * scale, 100.0 * st["relative_standard_error"], vs))

    row("peak pull-out force (kN)", "peak_pull_force_N", 1e-3, "%.2f", paper.PAPER_PEAK_FORCE_N,
        paper.MEASURED_PEAK_FORCE_N)
    row("leading-end displacement at peak (mm)", "leading_end_displacement_at_peak_m", 1e3, "%.1f",
        paper.PAPER_PEAK_DISPLACEMENT_M, paper.MEASURED_PEAK_DISPLACEMENT_M)
    row("leading-end strain at peak (µε)", "leading_end_strain_at_peak", 1e6, "%.0f", paper.PAPER_PEAK_STRAIN,
        paper.MEASURED_PEAK_STRAIN)
    lines += ["", "Spread: the %s of the %d runs: one packing strays that far from their mean. The mean itself "
              "strays from the mean of many packings by the standard error, s / √n." % (summary["ensemble"]["spread"], n),
              "", pullout_report.expected_error_line(summary.get("expected_error")),
              "", "| seed | peak (kN) | at (mm) | strain at peak (µε) | wall time (s) | report |",
              "|---|---|---|---|---|---|"]
    for r in runs:
        h = r["headline"]
        lines.append("| %d | %.2f | %.1f | %.0f | %.0f | [%s](%s/report.md) |" % (
            r["seed"], h.get("peak_pull_force_N", float("nan")) / 1e3,
            h.get("leading_end_displacement_at_peak_m", float("nan")) * 1e3,
            h.get("leading_end_strain_at_peak", float("nan")) * 1e6,
            r["summary"].get("wall_time_s") or float("nan"), r["folder"], r["folder"]))
    lines += ["", "![force-displacement](plots/force_displacement.png)", "![strain](plots/strain.png)"]
    return lines


def write_report(results, case_name=None, wall_time=None):
    summary, runs = summarise(results, case_name, wall_time)
    plots = os.path.join(results, "plots")
    os.makedirs(plots, exist_ok=True)
    plot_ensemble(runs, "force", 1e-3, "pull-out force (kN)",
                  (paper.PAPER_PEAK_DISPLACEMENT_M, paper.PAPER_PEAK_FORCE_N),
                  (paper.MEASURED_PEAK_DISPLACEMENT_M, paper.MEASURED_PEAK_FORCE_N),
                  os.path.join(plots, "force_displacement.png"))
    plot_ensemble(runs, "strain", 1e6, "leading-end strain (µε)",
                  (paper.PAPER_PEAK_DISPLACEMENT_M, paper.PAPER_PEAK_STRAIN),
                  (paper.MEASURED_PEAK_DISPLACEMENT_M, paper.MEASURED_PEAK_STRAIN),
                  os.path.join(plots, "strain.png"))
    with open(os.path.join(results, "summary.json"), "w") as fh:
        json.dump(summary, fh, indent=2)
    with open(os.path.join(results, "report.md"), "w") as fh:
        fh.write("\n".join(report_lines(summary, runs)) + "\n")
    return summary


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results")
    parser.add_argument("--case-name", default=None)
    parser.add_argument("--wall-time", type=float, default=None)
    args = parser.parse_args(argv)
    try:
        summary = write_report(args.results, args.case_name, args.wall_time)
    except EnsembleError as error:
        print("ensemble_report: error: %s" % error, file=sys.stderr)
        return 1
    st = summary["ensemble"]["statistics"]["peak_pull_force_N"]
    print("ensemble of %d packings: peak pull force %.0f N ± %.0f N (standard error %.0f N); report %s" % (
        st["n"], st["mean"], st["spread"], st["standard_error"], os.path.join(args.results, "report.md")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
