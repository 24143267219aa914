#!/usr/bin/env python3
"""Predicts the step time and parallel efficiency of fdcosim-dem's domain
decomposition on the paper's whole test chamber from two measured figures:

  - the compute rate of one core, particle-steps per second (the 1-rank MPI
    run of scaling_bench.py on the 100k box, `mpi_1r`);
  - the halo volume: bytes a rank sends per step across one face of unit
    area, the 2-rank run's halo_bytes_per_step over its cut area (the 100k
    box's first line `# box X0 Y0 Z0 X1 Y1 Z1`, cut across the axis of the
    least area as DomainDecomposition::grid_for does).

The model (every assumption is printed with the figures):

  step time  T = T_compute + T_halo + T_allreduce, no overlap
  T_compute  = grains per rank / rate             (cost per grain as measured)
  T_halo     = sum over cut axes of 2 x (latency + bytes of one face / bandwidth)
               (one message per face and step, down then up, as forward() sends)
  bytes      = q x face area, q = q_bench x (reach x grain density) / (the bench's)
  T_allreduce = 2 x log2(ranks) x latency        (two small sums a step)
  efficiency = T_compute / T
The grid of ranks is chosen by the rule of DomainDecomposition::grid_for,
re-implemented here: the least total cut area among the grids whose inner
subdomains are at least the ghost reach (2 r_max + skin) wide.

usage: network_model.py [--measured scaling.json] [--rate P] [--halo-bytes-per-m2 Q
                        --bench-reach R --bench-density N] [--ranks 8,64,512]
                        [--network NAME:GBIT_PER_S:LATENCY_US ...] [--box LX,LY,LZ]
                        [--grains N] [--r-max R] [--skin S] [--json OUT]
"""
import argparse
import json
import math
import sys

# The paper's test chamber (section 3: 3.8 m long, 2.5 m wide, 1.3 m high,
# 4 900 000 particles) at the paper-resolution grading (cases/pullout_mdpe:
# d50 = 15 mm, diameters 10.5-25 mm, so r_max = 12.5 mm) with a Verlet skin of
# 1.05 mm (0.1 x the smallest diameter, as tests/dem_mpi's grid test; the
# engine's default 0.1 x the smallest radius would give 0.525 mm and a 2 %
# smaller reach).
CHAMBER_BOX = (3.8, 2.5, 1.3)
CHAMBER_GRAINS = 4.9e6
CHAMBER_R_MAX = 0.0125
CHAMBER_SKIN = 0.00105
DEFAULT_RANKS = (8, 64, 512)
DEFAULT_NETWORKS = ("InfiniBand-class:100:1.5", "Ethernet:10:20")
ALLREDUCES_PER_STEP = 2  # the walls' sums; the rebuild test's largest displacement with the error flag
MESSAGES_PER_CUT_AXIS = 2  # one per face: the ghosts' motion down, then up (DomainDecomposition::forward)


def grid_for(extent, n_ranks, reach):
    """DomainDecomposition::grid_for's rule: among the grids nx x ny x nz = n_ranks
    whose inner subdomains are at least `reach` wide (an axis of 1 or 2
    subdomains has none: the outer two reach to the walls), the one of the
    least cut area, the first found on a tie (nx, then ny ascending)."""
    best, best_area = None, math.inf
    for nx in range(1, n_ranks + 1):
        if n_ranks % nx:
            continue
        for ny in range(1, n_ranks // nx + 1):
            if (n_ranks // nx) % ny:
                continue
            dims = (nx, ny, n_ranks // nx // ny)
            if any(d > 2 and extent[a] / d < reach for a, d in enumerate(dims)):
                continue
            area = cut_area(extent, dims)
            if area < best_area * (1.0 - 1e-9):
                best, best_area = dims, area
    if best is None:
        raise ValueError("the box %g x %g x %g m cannot be cut into %d subdomains each at least the ghost reach "
                         "wide (2 r_max + skin = %g m): fewer ranks" % (extent[0], extent[1], extent[2], n_ranks,
                                                                        reach))
    return best


def cut_area(extent, dims):
    """The total area of the cut planes of a grid of dims subdomains."""
    lx, ly, lz = extent
    return (dims[0] - 1) * ly * lz + (dims[1] - 1) * lx * lz + (dims[2] - 1) * lx * ly


def ghosts_within_reach(area, reach, density):
    """Grains within `reach` of a face of `area` in a bed of `density` grains/m³:
    the ghosts one face sends (the model's proportionality)."""
    return area * reach * density


def face_areas(extent, dims, reach):
    """The area of one face of an inner subdomain for each cut axis. The axes
    are swapped in order x, y, z and each swap sends the ghosts received along
    the earlier axes too (the corner neighbours' grains in two hops), so a face
    is wider by the two ghost layers of every earlier cut axis."""
    widths = [extent[a] / dims[a] for a in range(3)]
    areas = {}
    for a in range(3):
        if dims[a] == 1:
            continue
        area = 1.0
        for b in range(3):
            if b != a:
                area *= widths[b] + (2.0 * reach if b < a and dims[b] > 1 else 0.0)
        areas[a] = area
    return areas


class Network:
    def __init__(self, text):
        parts = text.split(":")
        try:
            name, gbit, latency_us = parts[0], float(parts[1]), float(parts[2])
        except (IndexError, ValueError):
            raise ValueError("--network %s: expected NAME:GBIT_PER_S:LATENCY_US (e.g. Ethernet:10:20)" % text)
        if len(parts) != 3 or not name or gbit <= 0 or latency_us < 0:
            raise ValueError("--network %s: expected NAME:GBIT_PER_S:LATENCY_US with a bandwidth > 0 and a "
                             "latency >= 0" % text)
        self.name = name
        self.bytes_per_s = gbit * 1e9 / 8.0
        self.latency = latency_us * 1e-6
        self.text = "%s (%g Gb/s, %g us)" % (name, gbit, latency_us)


def predict(extent, grains, reach, n_ranks, rate, halo_bytes_per_m2, network):
    """One configuration's step: its grid, the traffic of an inner rank and the times."""
    dims = grid_for(extent, n_ranks, reach)
    density = grains / (extent[0] * extent[1] * extent[2])
    faces = face_areas(extent, dims, reach)
    message_bytes = {a: halo_bytes_per_m2 * area for a, area in faces.items()}
    grains_per_rank = grains / n_ranks
    t_compute = grains_per_rank / rate
    t_halo = sum(MESSAGES_PER_CUT_AXIS * (network.latency + b / network.bytes_per_s) for b in message_bytes.values())
    t_allreduce = ALLREDUCES_PER_STEP * math.log2(n_ranks) * network.latency if n_ranks > 1 else 0.0
    t_step = t_compute + t_halo + t_allreduce
    ghosts = sum(MESSAGES_PER_CUT_AXIS * ghosts_within_reach(area, reach, density) for area in faces.values())
    return {
        "ranks": n_ranks, "network": network.name, "dims": list(dims), "grains_per_rank": grains_per_rank,
        "messages_per_step": MESSAGES_PER_CUT_AXIS * len(faces) + (ALLREDUCES_PER_STEP if n_ranks > 1 else 0),
        "halo_bytes_per_step": MESSAGES_PER_CUT_AXIS * sum(message_bytes.values()),
        "largest_message_bytes": max(message_bytes.values(), default=0.0),
        "ghosts_per_rank": ghosts, "ghost_share": ghosts / grains_per_rank,
        "t_compute": t_compute, "t_halo": t_halo, "t_allreduce": t_allreduce, "t_step": t_step,
        "efficiency": t_compute / t_step, "speedup": n_ranks * t_compute / t_step,
    }


def require(value, name, what):
    if value is None:
        raise ValueError("%s: not given and no --measured file: expected %s" % (name, what))
    if not value > 0:
        raise ValueError("%s %r: expected %s, a number > 0" % (name, value, what))
    return value


def measured_inputs(path):
    """The rate, the halo volume and the bench scene's reach and density from scaling_bench.py's JSON."""
    with open(path) as fh:
        result = json.load(fh)
    try:
        configurations = {c["name"]: c for c in result["configurations"]}
        one_rank, two_ranks = configurations["mpi_1r"], configurations["mpi_2r"]
        packing = result["packings"][two_ranks["packing"]]
        run = two_ranks["runs"][0]
        box, reach = packing["box"], packing["reach"]
        halo_bytes, ghosts = float(run["halo_bytes_per_step"]), float(run["ghosts"])
        rate = float(one_rank["median_particle_steps_per_s"])
        particles = float(packing["particles"])
    except (KeyError, IndexError, TypeError, ValueError) as error:
        raise ValueError("--measured %s: not a scaling_bench.py result (missing or bad %s): expected its "
                         "scaling.json with the configurations mpi_1r and mpi_2r" % (path, error))
    extent = (box[3] - box[0], box[4] - box[1], box[5] - box[2])
    dims = grid_for(extent, 2, reach)
    area = cut_area(extent, dims)
    density = particles / (extent[0] * extent[1] * extent[2])
    return {
        "source": path, "rate": rate, "rate_from": "mpi_1r (1 rank, 1 thread, %s box)" % one_rank["packing"],
        "halo_bytes_per_m2": halo_bytes / area, "bench_reach": reach, "bench_density": density,
        "bench": {"box_extent": list(extent), "dims_2_ranks": list(dims), "cut_area": area,
                  "halo_bytes_per_step": halo_bytes, "ghosts_per_face": ghosts / 2.0,
                  "ghosts_per_face_model": ghosts_within_reach(area, reach, density),
                  "bytes_per_ghost": halo_bytes / (ghosts / 2.0) if ghosts > 0 else float("nan"),
                  "rebuild_bytes_per_step": float(run["rebuild_bytes_per_step"])},
    }


def parse_list(text, name, kind, what):
    try:
        values = [kind(v) for v in text.split(",")]
    except ValueError:
        raise ValueError("%s %s: expected %s" % (name, text, what))
    return values


ASSUMPTIONS = [
    "compute scales with the grains per rank: each rank computes its grains at the measured per-core rate "
    "(the chamber's grains cost what the bench's do; the rate does not fall when all cores of a node share its "
    "memory bandwidth; the cuts balance the grains, imbalance 1)",
    "the ghosts' pair work (a pair of an own grain and a ghost is computed on both ranks) is not in the compute "
    "time: the ghost % column (ghosts per own grain) bounds it as a share of the rank's own pair work",
    "the halo volume of a face is proportional to its area x reach x grain number density (the ghosts within "
    "reach of the face, 72 bytes each: position, velocity, spin), scaled from the bench by reach x density",
    "messages: 2 per cut axis per step (one per face, down then up, each a full-duplex exchange taking "
    "latency + bytes / bandwidth), the busiest (inner) rank's; every message crosses the network at the full "
    "link bandwidth (no link shared by the ranks of a node, no faster path inside a node), no contention",
    "2 allreduces per step (recursive doubling: log2(ranks) x latency each; their few dozen doubles cost no "
    "bandwidth)",
    "no overlap of communication and computation",
    "the rebuilds' traffic (ghost lists, migration; rare in a quasi-static bed) is left out",
]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--measured", help="scaling_bench.py's scaling.json (the measured inputs)")
    parser.add_argument("--rate", type=float, help="particle-steps per second of one core (overrides --measured)")
    parser.add_argument("--halo-bytes-per-m2", type=float,
                        help="bytes a rank sends per step across a face of 1 m² in the bench scene")
    parser.add_argument("--bench-reach", type=float, help="the bench scene's 2 r_max + skin, m")
    parser.add_argument("--bench-density", type=float, help="the bench scene's grains per m³ of its box")
    parser.add_argument("--ranks", default=",".join(str(r) for r in DEFAULT_RANKS),
                        help="rank counts (default 8,64,512)")
    parser.add_argument("--network", action="append",
                        help="NAME:GBIT_PER_S:LATENCY_US, repeatable (default %s)" % " and ".join(DEFAULT_NETWORKS))
    parser.add_argument("--box", default=",".join(str(v) for v in CHAMBER_BOX), help="LX,LY,LZ of the chamber, m")
    parser.add_argument("--grains", type=float, default=CHAMBER_GRAINS, help="grains in the chamber")
    parser.add_argument("--r-max", type=float, default=CHAMBER_R_MAX, help="largest radius, m")
    parser.add_argument("--skin", type=float, default=CHAMBER_SKIN, help="Verlet skin, m")
    parser.add_argument("--json", help="write the predictions here")
    args = parser.parse_args()
    try:
        inputs = measured_inputs(args.measured) if args.measured else {"source": "arguments", "rate_from": "--rate"}
        for key, name in (("rate", "--rate"), ("halo_bytes_per_m2", "--halo-bytes-per-m2"),
                          ("bench_reach", "--bench-reach"), ("bench_density", "--bench-density")):
            given = getattr(args, key)
            if given is not None:
                inputs[key] = given
                if key == "rate":
                    inputs["rate_from"] = "--rate"
        rate = require(inputs.get("rate"), "--rate", "particle-steps per second of one core")
        q_bench = require(inputs.get("halo_bytes_per_m2"), "--halo-bytes-per-m2",
                          "bytes per step across 1 m² of a face in the bench")
        bench_reach = require(inputs.get("bench_reach"), "--bench-reach", "the bench's 2 r_max + skin in m")
        bench_density = require(inputs.get("bench_density"), "--bench-density", "the bench's grains per m³")
        extent = parse_list(args.box, "--box", float, "three lengths LX,LY,LZ in m")
        if len(extent) != 3 or min(extent) <= 0:
            raise ValueError("--box %s: expected three lengths LX,LY,LZ > 0 in m" % args.box)
        grains = require(args.grains, "--grains", "the chamber's grain count")
        r_max = require(args.r_max, "--r-max", "the largest radius in m")
        skin = require(args.skin, "--skin", "the Verlet skin in m")
        ranks = parse_list(args.ranks, "--ranks", int, "rank counts >= 1, comma-separated")
        if min(ranks) < 1:
            raise ValueError("--ranks %s: expected rank counts >= 1" % args.ranks)
        networks = [Network(text) for text in (args.network or DEFAULT_NETWORKS)]
        reach = 2.0 * r_max + skin
        density = grains / (extent[0] * extent[1] * extent[2])
        q_chamber = q_bench * (reach * density) / (bench_reach * bench_density)
        predictions = [predict(extent, grains, reach, n, rate, q_chamber, net) for net in networks for n in ranks]
    except (ValueError, OSError) as error:
        sys.exit("network_model.py: %s" % error)

    print("fdcosim-dem on the test chamber %g x %g x %g m, %.3g grains (%.0f per m³), reach 2 r_max + skin = "
          "%.2f mm" % (extent[0], extent[1], extent[2], grains, density, 1e3 * reach))
    print("measured inputs (%s):" % inputs["source"])
    print("  compute rate: %.4e particle-steps/s per core, from %s" % (rate, inputs["rate_from"]))
    print("  halo: %.4e B per step per m² of a face in the bench (reach %.2f mm, %.0f grains per m³) -> %.4e in "
          "the chamber" % (q_bench, 1e3 * bench_reach, bench_density, q_chamber))
    bench = inputs.get("bench")
    if bench:
        print("  from the 2-rank run: grid %s of the %g x %g x %g m box, cut area %.4f m², %.0f B per step and "
              "rank, %.0f ghosts per face (cut area x reach x density: %.0f), %.1f B per ghost; rebuild traffic "
              "%.0f B per step and rank" % (
                  "x".join(str(d) for d in bench["dims_2_ranks"]), *bench["box_extent"], bench["cut_area"],
                  bench["halo_bytes_per_step"], bench["ghosts_per_face"], bench["ghosts_per_face_model"],
                  bench["bytes_per_ghost"], bench["rebuild_bytes_per_step"]))
    print("grids by DomainDecomposition::grid_for's rule (re-implemented here): the least cut area among the "
          "grids whose inner subdomains are at least the reach wide")
    print("\n%-18s %6s %-9s %11s %8s %11s %10s %10s %10s %10s %10s %8s %7s" % (
        "network", "ranks", "grid", "grains/rank", "ghost %", "halo B/step", "msgs/step", "compute ms", "halo ms",
        "reduce ms", "step ms", "effic.", "speedup"))
    for p in predictions:
        print("%-18s %6d %-9s %11.0f %8.1f %11.3e %10d %10.4f %10.4f %10.4f %10.4f %8.3f %7.1f" % (
            p["network"], p["ranks"], "x".join(str(d) for d in p["dims"]), p["grains_per_rank"],
            100 * p["ghost_share"], p["halo_bytes_per_step"], p["messages_per_step"], 1e3 * p["t_compute"],
            1e3 * p["t_halo"], 1e3 * p["t_allreduce"], 1e3 * p["t_step"], p["efficiency"], p["speedup"]))
    print("\nnetworks: %s" % "; ".join(n.text for n in networks))
    print("one core alone: %.3f s per step" % (grains / rate))
    print("assumptions:")
    for a in ASSUMPTIONS:
        print("  - " + a)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"inputs": {k: v for k, v in inputs.items()}, "chamber": {
                "box": extent, "grains": grains, "r_max": r_max, "skin": skin, "reach": reach,
                "halo_bytes_per_m2": q_chamber}, "assumptions": ASSUMPTIONS, "predictions": predictions}, fh, indent=1)


if __name__ == "__main__":
    main()
