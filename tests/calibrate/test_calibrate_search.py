#!/usr/bin/env python3
"""Unit tests of the search of `fdcosim calibrate` on a pull-out
(tools/calibrate_interface.py, find_angle) on synthetic monotone functions
of the angle, with the behaviour README "Calibrating the interface
friction" states:

- on f = a tan(angle) + b the tan-ratio is exact when b = 0 (2 runs), and
  the secant or regula falsi on tan(angle) after it lands on the root (at
  most 3 runs), from either side, with the tan-ratio clamped at a bound;
- a target beyond f(upper) or below f(lower) is reported not bracketed,
  with the bound's run the last one and on the same side;
- on curved monotone functions (exponential, cubic, superlinear in tan) it
  converges within 2 % in at most 8 runs, each run inside every bracket
  found before it; asked for 0.5 %, it converges or stops on a bracket
  narrower than 0.25 degree that holds the target; a jump in f ends on
  such a bracket;
- --max-runs, a start within tolerance, a start outside the bounds, and a
  noisy, non-monotone force all end inside the bounds and the run budget.

The angles are rounded to 0.001 degree as the runs are: on f = a tan + b
that moves the force by up to a sec^2(angle) * 0.0005 degree (in radians),
so "lands on the root" is asserted as within that of the target (plus
1e-12 relative for the arithmetic).

usage: test_calibrate_search.py TOOLS_DIR
"""
import math
import os
import random
import sys
import unittest

sys.path.insert(0, os.path.abspath(sys.argv.pop(1) if len(sys.argv) > 1 else
                                   os.path.join(os.path.dirname(__file__), "..", "..", "tools")))
import calibrate_interface as c  # noqa: E402

BOUNDS = (15.0, 45.0)


def rounding(a, angle, target):
    """The relative change of a tan + b when the angle is rounded to 0.001 degree."""
    return a * math.radians(0.0005) / math.cos(math.radians(angle)) ** 2 / target + 1e-12


def tan(angle):
    return math.tan(math.radians(angle))


def counted(f):
    calls = []

    def evaluate(angle, how):
        calls.append((angle, how))
        return f(angle)
    return evaluate, calls


def search(f, target, start=40.0, tolerance=0.02, max_runs=8, bounds=BOUNDS):
    evaluate, calls = counted(f)
    result = c.find_angle(evaluate, target, start, bounds, tolerance, max_runs)
    return result, calls


class CommonChecks(unittest.TestCase):
    def check_runs(self, result, calls, max_runs=8, bounds=BOUNDS):
        self.assertEqual([p["angle"] for p in result["points"]], [a for a, _ in calls])
        self.assertLessEqual(len(calls), max_runs)
        for angle, _ in calls:
            self.assertTrue(bounds[0] <= angle <= bounds[1], angle)
            self.assertEqual(angle, round(angle, 3))
        self.assertEqual(len(set(a for a, _ in calls)), len(calls), "no angle is run twice")


class LinearInTan(CommonChecks):
    """f = a tan(angle) + b: the pull-out's frictional part and a constant."""

    def test_tan_ratio_exact_without_offset(self):
        for a in (2000.0, 6000.0):
            for start in (20.0, 40.0):
                for target_angle in (17.0, 24.0, 33.0, 44.0):
                    f = lambda angle, a=a: a * tan(angle)  # noqa: E731
                    target = f(target_angle)
                    if abs(f(start) / target - 1) <= 0.02:
                        continue
                    result, calls = search(f, target, start)
                    self.check_runs(result, calls)
                    self.assertEqual(result["status"], "converged")
                    self.assertEqual([h for _, h in calls], ["start", "tan ratio"])
                    self.assertLessEqual(abs(result["points"][-1]["force"] / target - 1),
                                         rounding(a, target_angle, target))
                    self.assertEqual(result["best"], 1)

    def test_at_most_three_runs_with_an_offset(self):
        for a in (2000.0, 6000.0):
            for b in (-500.0, 800.0, 3000.0):
                for start in (20.0, 40.0):
                    for fraction in (0.02, 0.3, 0.5, 0.9, 0.98):
                        f = lambda angle, a=a, b=b: a * tan(angle) + b  # noqa: E731
                        target = f(BOUNDS[0]) + fraction * (f(BOUNDS[1]) - f(BOUNDS[0]))
                        result, calls = search(f, target, start)
                        self.check_runs(result, calls)
                        self.assertEqual(result["status"], "converged", (a, b, start, fraction, calls))
                        self.assertLessEqual(len(calls), 3, (a, b, start, fraction, calls))
                        best = result["points"][result["best"]]
                        self.assertLessEqual(abs(best["force"] / target - 1), 0.02)
                        if len(calls) == 3:  # the third run is the secant or regula falsi: on the root
                            self.assertLessEqual(abs(result["points"][2]["force"] / target - 1),
                                                 rounding(a, calls[2][0], target))
                        direction = math.copysign(1, target - f(start))
                        self.assertGreater(direction * (best["angle"] - start), 0, "moved toward the target")

    def test_tan_ratio_clamped_to_a_bound(self):
        f = lambda angle: 3000 * tan(angle) - 500  # noqa: E731
        target = f(44.0)  # the tan-ratio from 20 degrees asks for 56
        result, calls = search(f, target, start=20.0)
        self.check_runs(result, calls)
        self.assertEqual(calls[1], (45.0, "tan ratio, to the bound"))
        self.assertEqual(result["status"], "converged")
        self.assertEqual(len(calls), 3)
        self.assertEqual(calls[2][1], "regula falsi")


class NotBracketed(CommonChecks):
    def test_target_beyond_a_bound(self):
        f = lambda angle: 3000 * tan(angle) + 800  # noqa: E731
        for start, bound, factor in ((30.0, BOUNDS[1], 1.2), (40.0, BOUNDS[0], 0.8)):
            target = factor * f(bound)  # above f(upper), or below f(lower)
            result, calls = search(f, target, start=start)
            self.check_runs(result, calls)
            self.assertEqual(result["status"], "not_bracketed")
            self.assertEqual(calls[-1][0], bound)
            self.assertTrue(all((p["force"] < target) == (factor > 1) for p in result["points"]), "one side")
            self.assertLessEqual(len(calls), 3)
            self.assertIsNone(result["bracket"])

    def test_start_at_the_bound_stops_after_one_run(self):
        f = lambda angle: 3000 * tan(angle)  # noqa: E731
        result, calls = search(f, 2 * f(45.0), start=45.0)
        self.assertEqual(result["status"], "not_bracketed")
        self.assertEqual(len(calls), 1)

    def test_the_outcome_names_the_bound_and_the_forces(self):
        f = lambda angle: 3000 * tan(angle) + 800  # noqa: E731
        result, _ = search(f, 10000.0, start=30.0)
        options = {"target": 10000.0, "bounds": BOUNDS, "tolerance": 0.02, "max_runs": 8}
        line = c.outcome(result, [], options, c.DEFAULT_KEY)[0]
        self.assertIn("not bracketed: the target 10000 N is above the peak at the upper bound 45.000 deg (3800 N)",
                      line)
        for p in result["points"]:
            self.assertIn("%.3f deg %.0f N" % (p["angle"], p["force"]), line)


class Curved(CommonChecks):
    FUNCTIONS = {
        "exponential": lambda angle: 100 * math.exp(angle / 8.0),
        "cubic": lambda angle: 10 * angle ** 3,
        "dilating": lambda angle: 2000 * tan(angle) * (1 + 2 * tan(angle)),  # the normal force rises too
        "flat then steep": lambda angle: 500 + 20 * math.exp(angle / 6.0),  # x 50 over the bounds
        "power of tan": lambda angle: 40000 * tan(angle) ** 2.31,  # the quick case: 3.8 kN at 24, 16.5 kN at 40
    }

    def test_converges_within_the_tolerance(self):
        for name, f in self.FUNCTIONS.items():
            for start in (20.0, 40.0):
                for fraction in (0.1, 0.5, 0.9):
                    target = f(BOUNDS[0]) + fraction * (f(BOUNDS[1]) - f(BOUNDS[0]))
                    for tolerance in (0.02, 0.005):
                        result, calls = search(f, target, start, tolerance)
                        self.check_runs(result, calls)
                        where = (name, start, fraction, tolerance, calls)
                        self.check_inside_brackets(result, target)
                        if tolerance == 0.02 or result["status"] == "converged":
                            self.assertEqual(result["status"], "converged", where)
                            self.assertLessEqual(abs(result["points"][-1]["force"] / target - 1), tolerance, where)
                            continue
                        self.assertEqual(result["status"], "bracket", where)
                        below, above = result["bracket"]
                        self.assertLess(abs(above["angle"] - below["angle"]), c.MIN_BRACKET_DEG, where)
                        self.assertTrue(below["force"] < target < above["force"], where)

    def check_inside_brackets(self, result, target):
        low, high = BOUNDS
        for p in result["points"]:
            self.assertTrue(low <= p["angle"] <= high)
            if p["force"] < target:
                low = max(low, p["angle"])
            else:
                high = min(high, p["angle"])

    def test_illinois_halves_a_stuck_end(self):
        f = self.FUNCTIONS["flat then steep"]
        result, calls = search(f, f(25.0), start=30.0, tolerance=0.01, max_runs=12)
        self.assertEqual(result["status"], "converged")
        self.assertEqual([h for _, h in calls][:5], ["start", "tan ratio", "regula falsi", "regula falsi",
                                                     "Illinois"])
        self.assertLessEqual(len(calls), 8)

    def test_a_jump_ends_on_a_narrow_bracket(self):
        f = lambda angle: 1000.0 if angle < 30.1234 else 3000.0  # noqa: E731
        result, calls = search(f, 2000.0, start=20.0, max_runs=40)
        self.check_runs(result, calls, max_runs=40)
        self.assertEqual(result["status"], "bracket")
        below, above = result["bracket"]
        self.assertLess(abs(above["angle"] - below["angle"]), c.MIN_BRACKET_DEG)
        self.assertLess(below["angle"], 30.1234)
        self.assertGreaterEqual(above["angle"], 30.1234)
        self.assertTrue(below["angle"] < result["estimate"] < above["angle"])


class Budget(CommonChecks):
    def test_max_runs(self):
        f = Curved.FUNCTIONS["flat then steep"]
        result, calls = search(f, f(30.0), start=20.0, tolerance=1e-6, max_runs=3)
        self.assertEqual(result["status"], "max_runs")
        self.assertEqual(len(calls), 3)

    def test_start_within_tolerance_is_one_run(self):
        f = lambda angle: 3000 * tan(angle)  # noqa: E731
        result, calls = search(f, 1.01 * f(40.0), start=40.0)
        self.assertEqual((result["status"], len(calls)), ("converged", 1))

    def test_start_outside_the_bounds_is_clamped(self):
        f = lambda angle: 3000 * tan(angle)  # noqa: E731
        result, calls = search(f, f(30.0), start=50.0)
        self.assertEqual(calls[0], (45.0, "start"))
        self.assertEqual(result["status"], "converged")

    def test_noise_ends_inside_the_bounds_and_budget(self):
        for seed in range(40):
            rng = random.Random(seed)
            f = lambda angle: 3000 * tan(angle) * (1 + 0.08 * rng.uniform(-1, 1))  # noqa: E731
            result, calls = search(f, 2200.0, start=40.0, tolerance=0.005, max_runs=8)
            self.check_runs(result, calls)
            self.assertIn(result["status"], ("converged", "bracket", "max_runs", "not_bracketed"))


class Outputs(unittest.TestCase):
    def test_command_text_hides_the_launcher(self):
        self.assertEqual(c.command_text(["--fdcosim", "/b/fdcosim", "cases/x", "--target-peak-force", "6800",
                                         "--set", "a.b=\"c d\""]),
                         "fdcosim calibrate cases/x --target-peak-force 6800 --set 'a.b=\"c d\"'")

    def test_monotone_note(self):
        self.assertIsNone(c.monotone_note([{"angle": 20, "force": 1.0}, {"angle": 30, "force": 2.0}]))
        self.assertIn("fell from 2 N at 30.000 deg to 1 N at 31.000 deg",
                      c.monotone_note([{"angle": 31, "force": 1.0}, {"angle": 30, "force": 2.0}]))


if __name__ == "__main__":
    unittest.main(verbosity=2)
