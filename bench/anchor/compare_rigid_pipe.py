#!/usr/bin/python3
"""Compares the pull force of fdcosim's cases/rigid_pipe with its YADE twin
(rigid_pipe_yade.py) on a common displacement grid, from 0.1 mm on.

usage: /usr/bin/python3 bench/anchor/compare_rigid_pipe.py FDCOSIM_PULL.csv YADE.csv
           [--plot OUT.png] [--smooth MM] [--extra CSV LABEL ...] [--from MM]
           [--fd-ensemble CSV ...] [--yade-ensemble CSV ...] [--pair FD.csv YADE.csv ...]

Prints, for the YADE series against fdcosim's, the relative difference
(YADE - fdcosim) / fdcosim of the pull force: its largest magnitude and RMS
over the grid (fdcosim's record points from --from on, YADE interpolated
onto them), and its value at 0.1, 0.5, 1, 2 and 5 mm; the same once more with
both series smoothed by a running mean over --smooth mm (the record-to-record
scatter of either is a few per cent). Each --extra series (a variant of
either side) is compared with fdcosim's the same way. Both CSVs need the
columns displacement and pull_force (lines starting with '#' are skipped).

Ensembles: the pull of this 5 700-grain slice is chaotic past ~1 mm (a
relative change of 1e-4 in the pull speed moves fdcosim's own force by up
to ~20 %, see README.md), so one run of each side is compared with the
scatter of each. --fd-ensemble and --yade-ensemble add perturbed runs of
either side (e.g. the pull speed x (1 +- k 1e-4)) to the two base series;
then printed: the scatter of fdcosim's runs about its base run (the
largest |difference| any of them shows: the yardstick for one-run
comparisons), the two ensemble means and standard deviations at the listed
displacements, and the relative difference of the means with twice its
standard error. Perturbed runs of one packing stay correlated for the
first ~1 mm, so their standard error understates the uncertainty there;
--pair adds independent samples instead: fdcosim runs of other packings
(--set dem.packing.seed=N) each with its YADE twin, and the paired
differences (YADE - fdcosim) / fdcosim, the base pair included, are
averaged over the packings.
"""
import argparse
import numpy as np

POINTS_MM = [0.1, 0.5, 1.0, 2.0, 5.0]


def decorate_relative(ax, ylabel, title, fontsize, ncol=1):
    """A panel of relative differences: the +-10 % criterion dashed, zero, labels."""
    for y in (-10, 10):
        ax.axhline(y, color="r", lw=0.8, ls="--")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=fontsize, ncol=ncol)


def read(path):
    with open(path) as fh:
        lines = [l for l in fh if not l.startswith("#")]
    head = lines[0].strip().split(",")
    data = np.array([[float(v) for v in l.split(",")] for l in lines[1:] if l.strip()])
    col = {name: data[:, k] for k, name in enumerate(head)}
    return col["displacement"], col["pull_force"], col


def smooth(d, f, width):
    """Running mean over a window of `width` (m) of displacement, centred."""
    if width <= 0:
        return f
    out = np.empty_like(f)
    for k, x in enumerate(d):
        sel = np.abs(d - x) <= 0.5 * width
        out[k] = f[sel].mean()
    return out


def compare(d_ref, f_ref, d, f, start):
    end = min(d_ref.max(), d.max())
    grid = d_ref[(d_ref >= start - 1e-12) & (d_ref <= end + 1e-12)]
    ref = np.interp(grid, d_ref, f_ref)
    other = np.interp(grid, d, f)
    rel = (other - ref) / ref
    at = {}
    for mm in POINTS_MM:
        x = min(mm * 1e-3, end)
        r0, r1 = np.interp(x, d_ref, f_ref), np.interp(x, d, f)
        at[mm] = (r0, r1, (r1 - r0) / r0)
    k = int(np.argmax(np.abs(rel)))
    return {"grid": grid, "rel": rel, "max": float(np.abs(rel).max()), "max_at": float(grid[k]),
            "max_signed": float(rel[k]), "rms": float(np.sqrt(np.mean(rel ** 2))), "mean": float(rel.mean()),
            "at": at}


def report(name, c):
    print("%s: max |diff| %.1f %% (%+.1f %% at %.3f mm), RMS %.1f %%, mean %+.1f %%" % (
        name, 100 * c["max"], 100 * c["max_signed"], 1e3 * c["max_at"], 100 * c["rms"], 100 * c["mean"]))
    for mm, (r0, r1, rel) in c["at"].items():
        print("    at %4.1f mm: fdcosim %8.1f N, other %8.1f N, diff %+6.1f %%" % (mm, r0, r1, 100 * rel))


def ensembles(d0, f0, a, start):
    """Ensemble statistics on the base fdcosim run's grid from `start` on."""
    grid = d0[d0 >= start - 1e-12]
    series = {"fd": [(d0, f0)] + [read(p)[:2] for p in a.fd_ensemble],
              "yade": [read(a.yade_csv)[:2]] + [read(p)[:2] for p in a.yade_ensemble]}
    end = min(min(d.max() for d, _ in v) for v in series.values())
    grid = grid[grid <= end + 1e-12]
    out = {"grid": grid}
    for key, runs in series.items():
        F = np.array([np.interp(grid, d, f) for d, f in runs])
        sd = F.std(axis=0, ddof=1) if len(F) > 1 else np.zeros(len(grid))
        out[key] = (F.mean(axis=0), sd, F.min(axis=0), F.max(axis=0), len(F))
        out[key + "_all"] = F
    mf, sf, _, _, nf = out["fd"]
    my, sy, _, _, ny = out["yade"]
    out["mean_rel"] = (my - mf) / mf
    out["mean_rel_se"] = np.sqrt(sf ** 2 / nf + sy ** 2 / ny) / mf
    base = out["fd_all"][0]
    out["fd_members_rel"] = [(F - base) / base for F in out["fd_all"][1:]]
    print("== ensembles, from %.2f mm: fdcosim %d runs, YADE %d runs" % (a.start, nf, ny))
    if out["fd_members_rel"]:
        worst = [float(np.abs(r).max()) for r in out["fd_members_rel"]]
        print("  fdcosim's perturbed runs against its base run: max |diff| %.1f %% (median over runs %.1f %%, "
              "smallest %.1f %%)" % (100 * max(worst), 100 * float(np.median(worst)), 100 * min(worst)))
    rel, se = out["mean_rel"], out["mean_rel_se"]
    k = int(np.argmax(np.abs(rel)))
    print("  YADE mean against fdcosim mean: max |diff| %.1f %% (%+.1f %% +- %.1f %% (2 SE) at %.3f mm), RMS %.1f %%, "
          "mean %+.1f %%; outside 2 SE on %.0f %% of the grid" % (
              100 * abs(rel[k]), 100 * rel[k], 200 * se[k], 1e3 * grid[k], 100 * np.sqrt(np.mean(rel ** 2)),
              100 * rel.mean(), 100 * np.mean(np.abs(rel) > 2 * se)))
    for mm in POINTS_MM:
        x = min(mm * 1e-3, end)
        at = {key: np.array([np.interp(x, d, f) for d, f in runs]) for key, runs in series.items()}
        m0, m1 = at["fd"].mean(), at["yade"].mean()
        s0 = at["fd"].std(ddof=1) if len(at["fd"]) > 1 else 0.0
        s1 = at["yade"].std(ddof=1) if len(at["yade"]) > 1 else 0.0
        vals = [m0, s0, m1, s1, (m1 - m0) / m0, np.sqrt(s0 ** 2 / len(at["fd"]) + s1 ** 2 / len(at["yade"])) / m0]
        print("    at %4.1f mm: fdcosim %7.1f +- %5.1f N (sd %4.1f %%), YADE %7.1f +- %5.1f N (sd %4.1f %%), "
              "means differ %+5.1f %% +- %.1f %%" % (mm, vals[0], vals[1], 100 * vals[1] / vals[0], vals[2], vals[3],
                                                    100 * vals[3] / vals[2], 100 * vals[4], 200 * vals[5]))
    return out


def paired(a, start):
    """Paired differences over packings: the base pair and each --pair."""
    runs = [(a.fdcosim_csv, a.yade_csv)] + [tuple(p) for p in a.pair]
    data = [(read(f)[:2], read(y)[:2]) for f, y in runs]
    end = min(min(fd[0].max(), y[0].max()) for fd, y in data)
    grid = np.linspace(start, end, 500)
    rel = np.array([np.interp(grid, *y) / np.interp(grid, *fd) - 1 for fd, y in data])
    n = len(rel)
    mean = rel.mean(axis=0)
    se = rel.std(axis=0, ddof=1) / np.sqrt(n) if n > 1 else np.zeros(len(grid))
    names = ["packing %d" % (k + 1) for k in range(n)]
    print("== paired, %d packings (fdcosim run and its YADE twin each), from %.2f mm:" % (n, a.start))
    for k, (f, y) in enumerate(runs):
        c = compare(data[k][0][0], data[k][0][1], data[k][1][0], data[k][1][1], start)
        print("  %s (%s | %s): max |diff| %.1f %%, RMS %.1f %%, at 1 mm %+.1f %%, at 5 mm %+.1f %%" % (
            names[k], f, y, 100 * c["max"], 100 * c["rms"], 100 * c["at"][1.0][2], 100 * c["at"][5.0][2]))
    k = int(np.argmax(np.abs(mean)))
    print("  mean paired difference: max |diff| %.1f %% (%+.1f %% +- %.1f %% (2 SE) at %.2f mm), RMS %.1f %%, "
          "mean %+.1f %%" % (100 * abs(mean[k]), 100 * mean[k], 200 * se[k], 1e3 * grid[k],
                             100 * np.sqrt(np.mean(mean ** 2)), 100 * mean.mean()))
    for mm in POINTS_MM:
        x = min(mm * 1e-3, end)
        v = np.array([np.interp(x, *y) / np.interp(x, *fd) - 1 for fd, y in data])
        sev = v.std(ddof=1) / np.sqrt(n) if n > 1 else 0.0
        print("    at %4.1f mm: %s; mean %+5.1f %% +- %.1f %% (2 SE)" % (
            mm, " ".join("%+5.1f" % (100 * x_) for x_ in v), 100 * v.mean(), 200 * sev))
    return {"grid": grid, "rel": rel, "mean": mean, "se": se, "names": names}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("fdcosim_csv")
    ap.add_argument("yade_csv")
    ap.add_argument("--label", default="YADE 2023.02a")
    ap.add_argument("--extra", nargs=2, action="append", default=[], metavar=("CSV", "LABEL"),
                    help="another series (a variant) to compare with fdcosim's")
    ap.add_argument("--plot", default="", help="PNG to write")
    ap.add_argument("--smooth", type=float, default=0.1, help="running-mean window, mm (0: none)")
    ap.add_argument("--from", dest="start", type=float, default=0.1, help="first displacement compared, mm")
    ap.add_argument("--fd-ensemble", nargs="+", default=[], metavar="CSV",
                    help="perturbed fdcosim runs (with FDCOSIM_PULL.csv: the fdcosim ensemble)")
    ap.add_argument("--yade-ensemble", nargs="+", default=[], metavar="CSV",
                    help="perturbed YADE runs (with YADE.csv: the YADE ensemble)")
    ap.add_argument("--pair", nargs=2, action="append", default=[], metavar=("FD_CSV", "YADE_CSV"),
                    help="another packing: fdcosim's pull.csv and its YADE twin's CSV")
    a = ap.parse_args()

    d0, f0, _ = read(a.fdcosim_csv)
    series = [(a.label, a.yade_csv)] + [(label, path) for path, label in a.extra]
    start, width = a.start * 1e-3, a.smooth * 1e-3
    f0s = smooth(d0, f0, width)
    results = []
    for label, path in series:
        d, f, _ = read(path)
        raw = compare(d0, f0, d, f, start)
        sm = compare(d0, f0s, d, smooth(d, f, width), start) if width > 0 else None
        print("== %s (%s) against fdcosim (%s), from %.2f mm:" % (label, path, a.fdcosim_csv, a.start))
        report("  raw", raw)
        if sm is not None:
            report("  running mean over %.2f mm" % a.smooth, sm)
        verdict = "holds" if raw["max"] <= 0.10 else "does NOT hold"
        print("  10 %% everywhere (raw): %s" % verdict)
        results.append((label, d, f, raw, sm))

    ens = None
    if a.fd_ensemble or a.yade_ensemble:
        ens = ensembles(d0, f0, a, start)
    pairs = paired(a, start) if a.pair else None

    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        rows = 2 + bool(ens) + bool(pairs)
        fig, axes = plt.subplots(rows, 1, figsize=(8, 4 + 3 * rows), sharex=True,
                                 gridspec_kw={"height_ratios": [3, 2, 2, 2][:rows]})
        ax1, ax2 = axes[0], axes[1]
        if ens:
            g = 1e3 * ens["grid"]
            for key, colour, name in (("fd", "k", "fdcosim"), ("yade", "C0", "YADE")):
                m, sd, lo, hi, n = ens[key]
                ax1.fill_between(g, lo / 1e3, hi / 1e3, color=colour, alpha=0.12,
                                 label="%s: range of %d runs (pull speed x (1 + k 1e-4))" % (name, n))
        ax1.plot(1e3 * d0, f0 / 1e3, "k-", lw=1.2, label="fdcosim DEM")
        for label, d, f, raw, sm in results:
            ax1.plot(1e3 * d, f / 1e3, "-", lw=0.9, label=label)
            ax2.plot(1e3 * raw["grid"], 100 * raw["rel"], "-", lw=0.7, label=label + " (raw)")
            if sm is not None:
                ax2.plot(1e3 * sm["grid"], 100 * sm["rel"], "-", lw=1.5,
                         label=label + " (mean over %.2f mm)" % a.smooth)
        ax1.set_ylabel("pull force, kN")
        ax1.set_title("cases/rigid_pipe: fdcosim DEM and its YADE twin")
        ax1.grid(alpha=0.3)
        ax1.legend(fontsize=8)
        for y in (-10, 10):
            ax2.axhline(y, color="r", lw=0.8, ls="--")
        ax2.axhline(0, color="k", lw=0.5)
        ax2.axvline(a.start, color="0.5", lw=0.5, ls=":")
        ax2.set_ylabel("(other - fdcosim) / fdcosim, %")
        ax2.set_title("one run each", fontsize=9)
        ax2.grid(alpha=0.3)
        ax2.legend(fontsize=7)
        if ens:
            ax3 = axes[2]
            g = 1e3 * ens["grid"]
            for member in ens["fd_members_rel"]:
                ax3.plot(g, 100 * member, "-", color="0.6", lw=0.5)
            ax3.plot([], [], "-", color="0.6", lw=0.5, label="fdcosim perturbed runs against its base run")
            rel, se = ens["mean_rel"], ens["mean_rel_se"]
            ax3.fill_between(g, 100 * (rel - 2 * se), 100 * (rel + 2 * se), color="C3", alpha=0.2)
            ax3.plot(g, 100 * rel, "C3-", lw=1.5, label="YADE mean against fdcosim mean (band: 2 SE)")
            decorate_relative(ax3, "relative difference, %", "ensembles", fontsize=7)
        if pairs:
            ax4 = axes[-1]
            g = 1e3 * pairs["grid"]
            for k, rel in enumerate(pairs["rel"]):
                ax4.plot(g, 100 * rel, "-", lw=0.6, label=pairs["names"][k])
            m, se = pairs["mean"], pairs["se"]
            ax4.fill_between(g, 100 * (m - 2 * se), 100 * (m + 2 * se), color="k", alpha=0.15)
            ax4.plot(g, 100 * m, "k-", lw=1.8, label="mean over %d packings (band: 2 SE)" % len(pairs["rel"]))
            decorate_relative(ax4, "(YADE - fdcosim) / fdcosim, %", "packings (seeds), each with its YADE twin",
                              fontsize=6, ncol=2)
        axes[-1].set_xlabel("pipe displacement, mm")
        fig.tight_layout()
        fig.savefig(a.plot, dpi=120)
        print("plot: %s" % a.plot)


if __name__ == "__main__":
    main()
