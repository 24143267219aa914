"""The numbers of a speed-against-error study (tools/study.py): the scatter
over packing seeds, the error of a variant against the reference and
whether it exceeds that scatter, the Pareto front of error against cost, the
cheapest variant within a tolerance, and the difference of two
force-displacement curves. Pure functions of numbers (NumPy only), so that
tests/study/test_study_analysis.py checks them on synthetic values.

Conventions (README "Studies", docs/speed-vs-error.md):
- spread over seeds: none with 1 seed (reported as 0), half the range with
  2, the sample standard deviation (n - 1) with 3 or more;
- a difference is significant when |mean_v - mean_ref| > spread_v + spread_ref;
- an error counts only when it is significant: a variant is within a
  tolerance on a quantity when its difference is not significant, or when
  its relative error |mean_v - mean_ref| / |mean_ref| is at most the tolerance.
"""
import math

import numpy as np

SPREAD_NONE = "none (one seed)"
SPREAD_HALF_RANGE = "half the range"
SPREAD_STD = "sample standard deviation"


def spread_kind(n):
    """What spread() returns for n values."""
    if n <= 1:
        return SPREAD_NONE
    return SPREAD_HALF_RANGE if n == 2 else SPREAD_STD


def mean_spread(values):
    """(mean, spread, n) of the finite values; NaN mean when there are none."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    n = len(v)
    if n == 0:
        return float("nan"), float("nan"), 0
    if n == 1:
        return float(v[0]), 0.0, 1
    if n == 2:
        return float(v.mean()), float(0.5 * (v.max() - v.min())), 2
    return float(v.mean()), float(v.std(ddof=1)), n


def compare(mean_v, spread_v, mean_ref, spread_ref):
    """The error of a variant's mean against the reference's: the raw
    difference, the relative one (None when the reference is 0 or either is
    NaN) and whether it is beyond the combined scatter."""
    if not (math.isfinite(mean_v) and math.isfinite(mean_ref)):
        return {"difference": None, "relative": None, "significant": None}
    difference = mean_v - mean_ref
    relative = difference / abs(mean_ref) if mean_ref != 0 else None
    scatter = (spread_v if math.isfinite(spread_v) else 0.0) + (spread_ref if math.isfinite(spread_ref) else 0.0)
    return {"difference": difference, "relative": relative, "significant": bool(abs(difference) > scatter)}


def within(comparison, tolerance):
    """Whether the error of `comparison` (compare()) counts as within the
    relative `tolerance`: not significant, or significant but at most it."""
    if comparison["significant"] is None:
        return False
    if not comparison["significant"]:
        return True
    return comparison["relative"] is not None and abs(comparison["relative"]) <= tolerance


def pareto_front(points):
    """Indices of the non-dominated points, by increasing cost. `points` are
    (cost, error) pairs, both to be small; a point is dominated when another
    is no worse in both and better in one. Points with a NaN are left out."""
    finite = [(c, e, i) for i, (c, e) in enumerate(points) if math.isfinite(c) and math.isfinite(e)]
    front = []
    for c, e, i in finite:
        dominated = any(c2 <= c and e2 <= e and (c2 < c or e2 < e) for c2, e2, _ in finite)
        if not dominated:
            front.append((c, e, i))
    return [i for _, _, i in sorted(front)]


def cheapest_within(candidates, tolerance):
    """The cheapest candidate whose every comparison is within `tolerance`
    (within()), or None. `candidates` are dicts with "cost" and
    "comparisons" (a list of compare() results); among equal costs the first."""
    best = None
    for candidate in candidates:
        if not math.isfinite(candidate["cost"]):
            continue
        if all(within(c, tolerance) for c in candidate["comparisons"]):
            if best is None or candidate["cost"] < best["cost"]:
                best = candidate
    return best


def pull_branch(displacement, force):
    """The force against the leading-end displacement along the pull: the
    samples where the displacement reaches a new maximum (the hold before
    the pull, at zero displacement, gives its last sample), so the
    displacement strictly increases and the curve can be interpolated."""
    d = np.asarray(displacement, dtype=float)
    f = np.asarray(force, dtype=float)
    keep = []
    highest = -math.inf
    for k in range(len(d)):
        if d[k] > highest:
            keep.append(k)
            highest = d[k]
        elif keep and d[k] == d[keep[-1]] and k == keep[-1] + 1:
            keep[-1] = k  # the same displacement again (the hold): its latest force
    return d[keep], f[keep]


def common_grid(branches, n=101):
    """n displacements from 0 to the smallest final displacement of the
    branches (pull_branch() pairs): where every curve is defined."""
    top = min(float(d[-1]) for d, _ in branches)
    return np.linspace(0.0, top, n)


def on_grid(branch, grid):
    d, f = branch
    return np.interp(grid, d, f)


def curve_rms(force_v, force_ref, reference_peak):
    """RMS of the difference of two curves on the same grid, relative to
    the reference's peak force."""
    difference = np.asarray(force_v, dtype=float) - np.asarray(force_ref, dtype=float)
    return float(np.sqrt(np.mean(difference ** 2)) / abs(reference_peak))


def curves_mean_spread(curves):
    """Pointwise mean and spread (mean_spread's rule) of curves on one grid."""
    c = np.asarray(curves, dtype=float)
    if len(c) == 1:
        return c[0], np.zeros_like(c[0])
    if len(c) == 2:
        return c.mean(axis=0), 0.5 * (c.max(axis=0) - c.min(axis=0))
    return c.mean(axis=0), c.std(axis=0, ddof=1)


def curve_comparison(mean_v, spread_v, mean_ref, spread_ref, reference_peak):
    """The curve's RMS difference against the reference (relative to its
    peak), the RMS of the combined scatter on the same scale, and whether
    the difference is beyond it."""
    rms = curve_rms(mean_v, mean_ref, reference_peak)
    scatter = float(np.sqrt(np.mean((np.asarray(spread_v) + np.asarray(spread_ref)) ** 2)) / abs(reference_peak))
    return {"rms_relative": rms, "scatter_rms_relative": scatter, "significant": bool(rms > scatter)}
