#!/usr/bin/env python3
"""Unit tests of the study's numbers (tools/study_analysis.py) and of the
parts of tools/study.py that need no run (the study file, the log parsing,
the cost of a reused stage), on synthetic values with exact expected
results. They check the rules README "Studies" states: the spread over seeds
(none, half the range, the sample standard deviation), significance
(|difference| > spread_v + spread_ref, strictly), an error counting only
when significant, the Pareto front, the cheapest variant within a
tolerance, and the RMS difference of two curves over the pull.

Tolerances: the inputs are chosen exact in binary (halves, quarters, small
integers), so most results are compared exactly; where a square root or a
mean of non-dyadic numbers is taken, to 1e-12 relative, far above the
round-off of a few operations (1e-16) and far below any real difference.

usage: test_study_analysis.py TOOLS_DIR
"""
import math
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.abspath(sys.argv.pop(1) if len(sys.argv) > 1 else
                                   os.path.join(os.path.dirname(__file__), "..", "..", "tools")))
import study  # noqa: E402
import study_analysis as a  # noqa: E402

REL = 1e-12


class MeanSpread(unittest.TestCase):
    def test_one_seed_has_no_spread(self):
        self.assertEqual(a.mean_spread([2.5]), (2.5, 0.0, 1))
        self.assertEqual(a.spread_kind(1), a.SPREAD_NONE)

    def test_two_seeds_half_the_range(self):
        self.assertEqual(a.mean_spread([1.0, 3.0]), (2.0, 1.0, 2))
        self.assertEqual(a.spread_kind(2), a.SPREAD_HALF_RANGE)

    def test_three_seeds_sample_std(self):
        # deviations -2, -1, +3 from the mean 3: (4 + 1 + 9) / (3 - 1) = 7
        mean, spread, n = a.mean_spread([1.0, 2.0, 6.0])
        self.assertEqual((mean, n), (3.0, 3))
        self.assertAlmostEqual(spread, math.sqrt(7.0), delta=REL * math.sqrt(7.0))
        self.assertEqual(a.spread_kind(3), a.SPREAD_STD)

    def test_missing_values_are_left_out(self):
        self.assertEqual(a.mean_spread([1.0, None, float("nan"), 3.0]), (2.0, 1.0, 2))
        mean, spread, n = a.mean_spread([None])
        self.assertTrue(math.isnan(mean) and math.isnan(spread) and n == 0)


class Significance(unittest.TestCase):
    def test_beyond_the_combined_scatter(self):
        c = a.compare(10.5, 0.125, 10.0, 0.25)  # 0.5 > 0.375
        self.assertEqual(c, {"difference": 0.5, "relative": 0.05, "significant": True})

    def test_within_the_combined_scatter(self):
        c = a.compare(9.75, 0.125, 10.0, 0.25)  # 0.25 < 0.375
        self.assertEqual(c, {"difference": -0.25, "relative": -0.025, "significant": False})

    def test_at_the_scatter_is_not_significant(self):
        self.assertFalse(a.compare(10.5, 0.25, 10.0, 0.25)["significant"])  # 0.5 = 0.5: not beyond

    def test_single_seeds_make_every_difference_significant(self):
        self.assertTrue(a.compare(10.0 + 2 ** -20, 0.0, 10.0, 0.0)["significant"])

    def test_error_counts_only_when_significant(self):
        significant_5 = a.compare(10.5, 0.0, 10.0, 0.0)     # +5 %
        significant_6 = a.compare(10.625, 0.0, 10.0, 0.0)   # +6.25 %
        scatter_50 = a.compare(15.0, 4.0, 10.0, 2.0)        # +50 % but within 6
        self.assertTrue(a.within(significant_5, 0.05))      # at the tolerance
        self.assertFalse(a.within(significant_6, 0.05))
        self.assertTrue(a.within(scatter_50, 0.02))
        self.assertFalse(a.within({"difference": None, "relative": None, "significant": None}, 0.05))


class Pareto(unittest.TestCase):
    def test_front_by_cost(self):
        points = [(10, 5), (20, 1), (15, 6), (30, 0), (20, 2), (25, 1), (float("nan"), 0)]
        # (15, 6) is beaten by (10, 5); (20, 2) and (25, 1) by (20, 1); NaN is left out
        self.assertEqual(a.pareto_front(points), [0, 1, 3])

    def test_equal_points_both_stay(self):
        self.assertEqual(a.pareto_front([(10, 5), (10, 5)]), [0, 1])

    def test_cheapest_within(self):
        ok = {"difference": 0.0, "relative": 0.0, "significant": False}
        off_3 = {"difference": 0.3, "relative": 0.03, "significant": True}
        off_3_in_scatter = {"difference": 0.3, "relative": 0.03, "significant": False}
        candidates = [
            {"name": "reference", "cost": 100.0, "comparisons": [ok, ok]},
            {"name": "fast_3pc", "cost": 10.0, "comparisons": [off_3, ok]},
            {"name": "mid_scatter", "cost": 50.0, "comparisons": [ok, off_3_in_scatter]},
            {"name": "nan_cost", "cost": float("nan"), "comparisons": [ok, ok]},
        ]
        self.assertEqual(a.cheapest_within(candidates, 0.05)["name"], "fast_3pc")
        self.assertEqual(a.cheapest_within(candidates, 0.02)["name"], "mid_scatter")
        self.assertIsNone(a.cheapest_within(candidates[1:2], 0.02))


class Curves(unittest.TestCase):
    def test_pull_branch(self):
        # the hold at 0 keeps its last sample; the step back at 1.5 is dropped
        d, f = a.pull_branch([0, 0, 0, 1, 2, 1.5, 3], [5, 6, 7, 8, 9, 10, 11])
        self.assertEqual(list(d), [0, 1, 2, 3])
        self.assertEqual(list(f), [7, 8, 9, 11])

    def test_grid_and_interpolation(self):
        b1 = (a.np.array([0.0, 1.0, 3.0]), a.np.array([0.0, 2.0, 6.0]))
        b2 = (a.np.array([0.0, 2.0]), a.np.array([1.0, 5.0]))
        grid = a.common_grid([b1, b2], n=5)
        self.assertEqual(list(grid), [0.0, 0.5, 1.0, 1.5, 2.0])
        self.assertEqual(list(a.on_grid(b1, grid)), [0.0, 1.0, 2.0, 3.0, 4.0])
        self.assertEqual(list(a.on_grid(b2, grid)), [1.0, 2.0, 3.0, 4.0, 5.0])

    def test_rms_relative_to_the_reference_peak(self):
        self.assertEqual(a.curve_rms([4, -2, 4, -2], [1, 1, 1, 1], 4.0), 0.75)  # differences +-3

    def test_curve_scatter(self):
        mean, spread = a.curves_mean_spread([[1.0, 2.0], [3.0, 4.0]])
        self.assertEqual((list(mean), list(spread)), ([2.0, 3.0], [1.0, 1.0]))
        c = a.curve_comparison([4.0, 5.0], [1.0, 1.0], [2.0, 3.0], [0.5, 0.5], 4.0)
        self.assertEqual(c, {"rms_relative": 0.5, "scatter_rms_relative": 0.375, "significant": True})


class StudyFile(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        with open(os.path.join(self.dir.name, "case.toml"), "w") as fh:
            fh.write("[case]\nname = \"x\"\n")

    def tearDown(self):
        self.dir.cleanup()

    def load(self, text):
        path = os.path.join(self.dir.name, "s.toml")
        with open(path, "w") as fh:
            fh.write(text)
        return study.load_study(path)

    def error(self, text):
        with self.assertRaises(study.StudyError) as caught:
            self.load(text)
        return str(caught.exception)

    def test_axes_make_the_product_and_seeds_come_last(self):
        s = self.load('[study]\ncase = "case.toml"\nseeds = [3, 4]\nset = { "coupling.trace" = false }\n'
                      '[axes.scheme]\nkey = "coupling.scheme"\nvalues = ["serial", "parallel"]\n'
                      '[axes.sub]\nkey = "coupling.fe_subcycling"\nvalues = [true, false]\n')
        self.assertEqual([v["name"] for v in s["variants"]],
                         ["scheme=serial,sub=true", "scheme=serial,sub=false",
                          "scheme=parallel,sub=true", "scheme=parallel,sub=false"])
        self.assertEqual(s["name"], "s")
        self.assertEqual(study.arguments_of(s, s["variants"][3], 4),
                         ["coupling.trace=false", 'coupling.scheme="parallel"', "coupling.fe_subcycling=false",
                          "dem.packing.seed=4"])

    def test_a_nested_set_reads_as_dotted_keys(self):
        s = self.load('[study]\ncase = "case.toml"\n[[variants]]\nname = "v"\nset = { dem.soil.friction_angle = 40.0 }\n')
        self.assertEqual(s["variants"][0]["set"], {"dem.soil.friction_angle": 40.0})
        self.assertEqual(s["seeds"], [1])
        self.assertEqual((s["reference"]["name"], s["reference"]["set"]), ("reference", {}))
        self.assertEqual(s["reference"]["case_file"], s["case_file"])  # no case of its own: the study's

    def test_a_variant_equal_to_the_reference_shares_its_runs(self):
        s = self.load('[study]\ncase = "case.toml"\n[reference]\nname = "serial"\nset = { "coupling.scheme" = "serial" }\n'
                      '[[variants]]\nname = "same"\nset = { "coupling.scheme" = "serial" }\n'
                      '[[variants]]\nname = "par"\nset = { "coupling.scheme" = "parallel" }\n')
        runs = study.plan_runs(s, os.path.join(self.dir.name, "out"))
        self.assertEqual(len(runs), 2)
        self.assertIs(s["variants"][0]["runs"][0], s["reference"]["runs"][0])

    def test_a_variant_of_another_case_runs_that_case_and_shares_no_runs(self):
        os.makedirs(os.path.join(self.dir.name, "other"))
        with open(os.path.join(self.dir.name, "other", "case.toml"), "w") as fh:
            fh.write("[case]\nname = \"y\"\n")
        s = self.load('[study]\ncase = "case.toml"\n[reference]\nname = "fine"\ncase = "other"\n'
                      '[[variants]]\nname = "coarse"\n')
        runs = study.plan_runs(s, os.path.join(self.dir.name, "out"))
        self.assertEqual([r["case_file"] for r in runs],
                         [os.path.join(self.dir.name, "other", "case.toml"), os.path.join(self.dir.name, "case.toml")])
        self.assertNotEqual(runs[0]["inputs_hash"], runs[1]["inputs_hash"])  # the same --set, another case
        self.assertIn('reference.case = "elsewhere": expected a case folder',
                      self.error('[study]\ncase = "case.toml"\n[reference]\ncase = "elsewhere"\n'
                                 '[[variants]]\nname = "v"\n'))

    def test_an_unknown_key_is_named_with_its_value_and_what_was_expected(self):
        message = self.error('[study]\ncase = "case.toml"\nsedes = [1, 2]\n[[variants]]\nname = "v"\n')
        self.assertIn("unknown key study.sedes = [1, 2]: not a key of [study] (expected one of: name, case, "
                      "description, seeds, set)", message)
        message = self.error('[study]\ncase = "case.toml"\n[[variants]]\nname = "v"\nsett = {}\n')
        self.assertIn("unknown key variants[0].sett = {}", message)

    def test_bad_values_are_named(self):
        self.assertIn('study.seeds = [1, -2]: expected a non-empty array of distinct integers >= 0',
                      self.error('[study]\ncase = "case.toml"\nseeds = [1, -2]\n[[variants]]\nname = "v"\n'))
        self.assertIn('study.case = "nowhere.toml": expected a case folder',
                      self.error('[study]\ncase = "nowhere.toml"\n[[variants]]\nname = "v"\n'))
        self.assertIn("variants[0].set.dem.packing.seed = 3: expected no seed here",
                      self.error('[study]\ncase = "case.toml"\n[[variants]]\nname = "v"\nset = { "dem.packing.seed" = 3 }\n'))
        self.assertIn("no variants", self.error('[study]\ncase = "case.toml"\n'))
        self.assertIn('the name "reference" is given to more than one variant',
                      self.error('[study]\ncase = "case.toml"\n[[variants]]\nname = "reference"\n'))


class Logs(unittest.TestCase):
    def test_steps_and_fe_substeps_across_a_dt_change(self):
        with tempfile.TemporaryDirectory() as folder:
            os.makedirs(os.path.join(folder, "logs"))
            with open(os.path.join(folder, "logs", "coupler.log"), "w") as fh:
                fh.write("fdcosim-coupler: coupling dt = 2.5e-05 s (serial scheme, FE subcycles 3), 1000 steps to t = "
                         "0.025 s, 192 interface triangles over 104 vertices\n"
                         "fdcosim-coupler: fe stable dt now 1e-06 s: coupling dt 2.5e-05 s from step 400 "
                         "(FE subcycles 5, 1000 steps)\n"
                         "fdcosim-coupler: run complete: 1000 steps in 1.5 s (666 steps/s)\n")
            with open(os.path.join(folder, "logs", "dem.log"), "w") as fh:
                fh.write("packing /c/packing-1/packing.h5: 807 particles\n")
            n = study.log_numbers(folder)
        self.assertEqual((n["coupling_steps"], n["fe_subcycles"], n["fe_substeps"], n["particles"], n["scheme"]),
                         (1000, 5, 400 * 3 + 600 * 5, 807, "serial"))

    def test_a_reused_stage_costs_what_it_took_to_make(self):
        made = {"stages": {"packing": {"status": "made", "key": "k1", "made_s": 30.0}}, "timings": {"wall_s": 40.0}}
        reused = {"stages": {"packing": {"status": "reused", "key": "k1"}}, "timings": {"wall_s": 12.0}}
        unknown = {"stages": {"packing": {"status": "reused", "key": "k2"}}, "timings": {"wall_s": 12.0}}
        costs = study.stage_costs([made, reused, unknown])
        self.assertEqual(costs, {"k1": 30.0})
        self.assertEqual([study.cost_of(r, costs) for r in (made, reused, unknown)], [40.0, 42.0, 12.0])


if __name__ == "__main__":
    unittest.main(verbosity=2)
