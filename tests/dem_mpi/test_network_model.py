#!/usr/bin/env python3
"""Tests of the chamber performance model (bench/mpi/network_model.py):

- its grid choice is DomainDecomposition::grid_for's: the cases that
  tests/dem_mpi/test_decomposition.cpp pins for the engine (slabs for the
  pull-out box on 4 ranks, 16 x 2 x 2 on 64, a second cut direction for the
  chamber on 512, an error when no grid is the reach wide) give the same
  answer here;
- its halo volume, cut area x reach x grain density, counts the grains the
  decomposition would send across the cut of the bench's 100k box
  (bench/anchor/packing_100k.csv.gz, cut at the median of the grains' x as
  the equal-count cuts are), at the bench's reach and at twice it (the model
  scales the halo with the reach from the bench to the chamber). Tolerance
  5 %: the grains layer against walls and tile seams (a cut at a seam of the
  tiled packing holds 5-6 % fewer), while the 100k box's cut lies mid-tile;
- on fixed inputs, the predicted efficiency falls as the chamber is cut into
  more ranks (the compute per rank shrinks as 1/N, a face's halo only as
  N^-2/3 and the latency not at all) and is lower on the slower network at
  every rank count;
- bad input ends with a message naming the option and what was expected.

usage: test_network_model.py BENCH_DIR
"""
import gzip
import json
import os
import subprocess
import sys
import tempfile
import unittest

BENCH = os.path.abspath(sys.argv.pop(1) if len(sys.argv) > 1 else
                        os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
MODEL = os.path.join(BENCH, "mpi", "network_model.py")
sys.path.insert(0, os.path.join(BENCH, "mpi"))
import network_model as model  # noqa: E402

PAPER_REACH = 2 * 0.0125 + 0.00105  # the paper-resolution grading's 2 r_max + skin


def read_packing(path):
    with gzip.open(path, "rt") as fh:
        box = [float(v) for v in fh.readline().split()[2:8]]
        grains = [tuple(float(v) for v in line.split(",")) for line in fh if line.strip()]
    return box, grains


class GridIsTheEngines(unittest.TestCase):
    def test_the_engines_pinned_cases(self):
        self.assertEqual(model.grid_for((3.8, 0.5, 0.5), 4, PAPER_REACH), (4, 1, 1))
        self.assertEqual(model.grid_for((3.8, 0.5, 0.5), 64, PAPER_REACH), (16, 2, 2))
        chamber = model.grid_for((3.8, 2.5, 1.3), 512, PAPER_REACH)
        self.assertEqual(chamber[0] * chamber[1] * chamber[2], 512)
        self.assertGreater(chamber[1], 1)
        with self.assertRaises(ValueError):
            model.grid_for((0.1, 0.1, 0.1), 64, PAPER_REACH)

    def test_the_bench_box_is_cut_across_its_length(self):
        self.assertEqual(model.grid_for((2.5, 0.5, 0.466955), 2, 0.02), (2, 1, 1))


class HaloIsAreaTimesReachTimesDensity(unittest.TestCase):
    def test_grains_within_reach_of_the_100k_cut(self):
        box, grains = read_packing(os.path.join(BENCH, "anchor", "packing_100k.csv.gz"))
        extent = (box[3] - box[0], box[4] - box[1], box[5] - box[2])
        dims = model.grid_for(extent, 2, 0.02)
        axis = dims.index(2)
        coordinates = sorted(g[axis] for g in grains)
        cut = 0.5 * (coordinates[len(coordinates) // 2 - 1] + coordinates[len(coordinates) // 2])
        density = len(grains) / (extent[0] * extent[1] * extent[2])
        r_max = max(g[3] for g in grains)
        r_min = min(g[3] for g in grains)
        bench_reach = 2 * r_max + 0.1 * r_min
        for reach in (bench_reach, 2 * bench_reach):
            expected = model.ghosts_within_reach(model.cut_area(extent, dims), reach, density)
            below = sum(1 for x in coordinates if cut - reach <= x < cut)
            above = sum(1 for x in coordinates if cut <= x < cut + reach)
            for side, count in (("below", below), ("above", above)):
                with self.subTest(reach=reach, side=side):
                    self.assertLess(abs(count / expected - 1.0), 0.05,
                                    "%d grains within %.4f m %s the cut, the model %.0f" % (count, reach, side,
                                                                                           expected))


def run_model(*arguments):
    return subprocess.run([sys.executable, MODEL, *arguments], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True)


FIXED_INPUTS = ["--rate", "1e7", "--halo-bytes-per-m2", "2.5e5", "--bench-reach", "0.02",
                "--bench-density", "1.7e5"]


class EfficiencyFalls(unittest.TestCase):
    def test_with_the_ranks_and_with_a_slower_network(self):
        with tempfile.TemporaryDirectory() as folder:
            out = os.path.join(folder, "model.json")
            result = run_model(*FIXED_INPUTS, "--ranks", "8,64,512", "--network", "fast:100:1.5",
                               "--network", "slow:10:20", "--json", out)
            self.assertEqual(result.returncode, 0, result.stderr)
            with open(out) as fh:
                predictions = json.load(fh)["predictions"]
        efficiency = {(p["network"], p["ranks"]): p["efficiency"] for p in predictions}
        for network in ("fast", "slow"):
            series = [efficiency[(network, n)] for n in (8, 64, 512)]
            self.assertTrue(series[0] > series[1] > series[2], "%s: %s" % (network, series))
        for n in (8, 64, 512):
            self.assertLess(efficiency[("slow", n)], efficiency[("fast", n)])


class BadInput(unittest.TestCase):
    def test_names_the_option(self):
        for arguments, option in (([*FIXED_INPUTS[:1], "0", *FIXED_INPUTS[2:]], "--rate"),
                                  ([*FIXED_INPUTS, "--network", "lan:0:5"], "--network lan:0:5"),
                                  ([*FIXED_INPUTS, "--ranks", "8,x"], "--ranks 8,x"),
                                  (FIXED_INPUTS[2:], "--rate")):
            with self.subTest(option=option):
                result = run_model(*arguments)
                self.assertNotEqual(result.returncode, 0)
                self.assertIn(option, result.stderr)


if __name__ == "__main__":
    unittest.main()
