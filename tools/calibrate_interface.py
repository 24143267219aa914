#!/usr/bin/env python3
"""The interface friction of a pull-out case matched to a target peak pull
force (README "Calibrating the interface friction"), as the paper set its
own "by matching the experimental results" (section 3.3).

usage: fdcosim calibrate CASE --target-peak-force N [--key KEY] [--set KEY=VALUE ...]
                         [--tolerance 0.02] [--bounds 15,45] [--max-runs 8] [--out DIR]
                         [--stage-cache DIR]

CASE is a pull-out case ([dem] scene = "pullout"; a triaxial case goes to
fdcosim-calibrate). The peak pull force rises with the interface friction
angle, its frictional part roughly as tan(angle): the search starts at the
case's angle (or the one --set gives the key), runs the angle the tan-ratio
points at (tan a1 = tan a0 * target / peak0), and, once the target lies
between two runs, regula falsi with the Illinois rule on tan(angle),
bracketed (before that, the secant through the last two runs, up to a
bound). It stops when a run's peak is within the tolerance of the target,
when the bracket is narrower than 0.25 degrees, after --max-runs runs, or
when a bound's run is still on the same side of the target (not
bracketed). Angles are run to 0.001 degree.

Every run is `fdcosim run CASE --set ... --set KEY=ANGLE --out DIR/runs/...`
(tools/study.py's runner and records), so a rerun of the command does not
redo a completed run, and the stage cache is shared (a packing keyed on
[dem.interface], as the pull-out cases', is made once per angle). Before
anything runs, the options are checked and the case with every --set and
the key at each bound with `fdcosim check`.

Writes DIR/calibration.md and calibration.json (default
results/calibrate-<case name>) and prints the table of runs as it goes,
then the matched angle, the --set line and the comment to paste into the
case. Exit 0 when a run is within the tolerance, 2 when the search ended
without one (not bracketed, bracket narrow, --max-runs), 1 on an error,
130 when interrupted.
"""
import argparse
import json
import math
import os
import shlex
import signal
import subprocess
import sys
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import study  # noqa: E402

DEFAULT_KEY = "dem.interface.friction_angle"
MIN_BRACKET_DEG = 0.25   # the search stops when the target lies between two runs closer than this
ANGLE_DIGITS = 3         # angles are run rounded to 0.001 degree: a rerun makes the same --set and folders
SOURCE_ARGV = "--fdcosim"


class CalibrationError(Exception):
    """Bad input: the message names the option, its value and what was expected."""


class RunFailed(Exception):
    pass


# ------------------------------------------------------------- the search

def tan_of(angle):
    return math.tan(math.radians(angle))


def angle_of(x):
    return math.degrees(math.atan(x))


def find_angle(evaluate, target, start, bounds, tolerance, max_runs, min_bracket=MIN_BRACKET_DEG,
               digits=ANGLE_DIGITS):
    """The angle in `bounds` (degrees, 0 < lower < upper < 90) whose force
    evaluate(angle, how) -> N is `target`, for a force that rises with the
    angle. Every angle evaluated is inside the bounds, rounded to `digits`.

    First `start` (clamped into the bounds); then the angle of the
    tan-ratio, tan a = tan a0 * target / f(a0); while the target is not
    bracketed, the secant in tan(angle) through the last two runs, pushed to
    the bound it points beyond; once bracketed, regula falsi in tan(angle)
    with the Illinois rule (the residual of an end kept twice is halved),
    a bisection where round-off would leave the bracket. On f = a tan + b
    the secant and regula falsi land on the root: at most 3 evaluations.

    Returns {"status", "points": [{"angle", "force", "how"}] in order,
    "best": index of the point nearest the target, "bracket": None or
    [below, above] (the points either side of the target), "estimate": the
    angle linear in tan(angle) between them (None without a bracket)}.
    status: "converged" (a point within tolerance: |f/target - 1| <=
    tolerance), "bracket" (the bracket narrower than min_bracket degrees),
    "not_bracketed" (a bound's point still on the same side: its force
    below the target at the upper bound, above at the lower), "max_runs".
    """
    lower, upper = bounds
    points = []

    def clamp(angle):
        return round(min(max(angle, lower), upper), digits)

    def measure(angle, how):
        points.append({"angle": angle, "force": float(evaluate(angle, how)), "how": how})
        return points[-1]

    def within(point):
        return abs(point["force"] / target - 1.0) <= tolerance

    def finish(status, below=None, above=None):
        best = min(range(len(points)), key=lambda i: abs(points[i]["force"] - target))
        result = {"status": status, "points": points, "best": best, "bracket": None, "estimate": None}
        if below is not None and above is not None:
            result["bracket"] = [below, above]
            x = tan_of(below["angle"]) + (target - below["force"]) * (
                tan_of(above["angle"]) - tan_of(below["angle"])) / (above["force"] - below["force"])
            result["estimate"] = angle_of(x)
        return result

    point = measure(clamp(start), "start")
    if within(point):
        return finish("converged")
    # Until the target is bracketed every run is on one side of it.
    while all(p["force"] < target for p in points) or all(p["force"] > target for p in points):
        rising = points[0]["force"] < target  # the angle must rise
        bound = upper if rising else lower
        extreme = (max if rising else min)(points, key=lambda p: p["angle"])
        if extreme["angle"] == bound:
            return finish("not_bracketed")
        if len(points) >= max_runs:
            return finish("max_runs")
        last = points[-1]
        if len(points) == 1:
            how = "tan ratio"
            x = tan_of(last["angle"]) * target / last["force"] if last["force"] > 0 else math.inf
        else:
            how = "secant"
            previous = points[-2]
            slope = (last["force"] - previous["force"]) / (tan_of(last["angle"]) - tan_of(previous["angle"]))
            x = tan_of(last["angle"]) + (target - last["force"]) / slope if slope > 0 else math.inf * (1 if rising else -1)
        angle = clamp(angle_of(x)) if math.isfinite(x) and x > 0 else bound
        if (angle <= extreme["angle"]) if rising else (angle >= extreme["angle"]):
            angle = bound  # no step beyond the runs so far (round-off, or a force that fell): to the bound
        if angle == bound:
            how += ", to the bound"
        point = measure(angle, how)
        if within(point):
            return finish("converged")
    # Bracketed: the newest point and the nearest run on the other side.
    other = [p for p in points[:-1] if (p["force"] < target) != (point["force"] < target)]
    partner = min(other, key=lambda p: abs(p["angle"] - point["angle"]))
    below, above = (point, partner) if point["force"] < target else (partner, point)
    residual = {"below": below["force"] - target, "above": above["force"] - target}
    moved, halved = None, False  # the end the last step replaced; whether it halved the other's residual
    while True:
        if abs(above["angle"] - below["angle"]) < min_bracket:
            return finish("bracket", below, above)
        if len(points) >= max_runs:
            return finish("max_runs", below, above)
        x_below, x_above = tan_of(below["angle"]), tan_of(above["angle"])
        x = x_below - residual["below"] * (x_above - x_below) / (residual["above"] - residual["below"])
        angle, how = clamp(angle_of(x)), "Illinois" if halved else "regula falsi"
        low, high = sorted((below["angle"], above["angle"]))
        if not low < angle < high:
            angle, how = clamp(0.5 * (low + high)), "bisection"
        point = measure(angle, how)
        if within(point):
            return finish("converged", below, above)
        replaced = "below" if point["force"] < target else "above"
        if replaced == "below":
            below = point
        else:
            above = point
        residual[replaced] = point["force"] - target
        halved = moved == replaced  # Illinois: the other end stayed twice, halve its residual
        if halved:
            residual["above" if replaced == "below" else "below"] *= 0.5
        moved = replaced


# ------------------------------------------------------------- the options

def fail(option, value, expected):
    raise CalibrationError("%s %s: expected %s" % (option, value, expected))


def parse_number(option, text, expected):
    try:
        value = float(text)
    except (TypeError, ValueError):
        fail(option, text, expected)
    if not math.isfinite(value):
        fail(option, text, expected)
    return value


def parse_options(args):
    """Checks the options that need no case; returns {target, tolerance,
    bounds, max_runs, sets: [(key, value text, argument)]}."""
    expected_force = "a peak pull force in N > 0, e.g. 6800"
    target = parse_number("--target-peak-force", args.target_peak_force, expected_force)
    if target <= 0:
        fail("--target-peak-force", args.target_peak_force, expected_force)
    expected_tolerance = "a relative miss of the peak force in (0, 1), e.g. 0.02 for 2 %"
    tolerance = parse_number("--tolerance", args.tolerance, expected_tolerance)
    if not 0 < tolerance < 1:
        fail("--tolerance", args.tolerance, expected_tolerance)
    expected_bounds = "LOWER,UPPER in degrees with 0 < LOWER < UPPER < 90, e.g. 15,45"
    parts = args.bounds.split(",")
    if len(parts) != 2:
        fail("--bounds", args.bounds, expected_bounds)
    try:
        bounds = tuple(float(part) for part in parts)
    except ValueError:
        fail("--bounds", args.bounds, expected_bounds)
    if not 0 < bounds[0] < bounds[1] < 90:
        fail("--bounds", args.bounds, expected_bounds)
    expected_runs = "a whole number of runs >= 1, e.g. 8"
    try:
        max_runs = int(args.max_runs)
    except ValueError:
        fail("--max-runs", args.max_runs, expected_runs)
    if max_runs < 1:
        fail("--max-runs", args.max_runs, expected_runs)
    if not study.BARE_KEY.match(args.key):
        fail("--key", args.key, "a dotted key of the case, e.g. %s" % DEFAULT_KEY)
    sets = []
    for argument in args.set:
        key, equals, value = argument.partition("=")
        if not equals or not study.BARE_KEY.match(key.strip()) or not value.strip():
            fail("--set", argument, "KEY=VALUE with KEY a dotted key of the case, e.g. coupling.end_time=0.2")
        sets.append((key.strip(), value.strip(), argument))
    return {"target": target, "tolerance": tolerance, "bounds": bounds, "bounds_text": args.bounds,
            "max_runs": max_runs, "sets": sets}


def case_file_of(case):
    return os.path.join(case, "case.toml") if os.path.isdir(case) else case


def read_case(case):
    path = case_file_of(case)
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise CalibrationError("CASE %s: expected a case folder holding case.toml, or a .toml file "
                               "(%s is not there)" % (case, path))
    except tomllib.TOMLDecodeError as error:
        raise CalibrationError("CASE %s: expected a case file of valid TOML: %s" % (case, error))


def value_at(root, key):
    node = root
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def start_angle(root, options, key):
    """The search's first angle and where it comes from: the key's --set,
    the case's value, or (the case has none) the middle of the bounds."""
    for k, value, argument in reversed(options["sets"]):
        if k == key:
            return parse_number("--set", argument, "a number of degrees for the calibrated key %s" % key), \
                "--set %s" % argument
    value = value_at(root, key)
    if value is None:
        return 0.5 * sum(options["bounds"]), "the middle of --bounds (the case file has no %s)" % key
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        fail("--key", key, "a key holding an angle in degrees (the case has %s = %s)" % (key, study.toml_value(value)))
    return float(value), "the case"


def blamed_sets(output):
    """The --set arguments `fdcosim check` blames, with their reasons."""
    blamed = []
    for line in output.splitlines():
        if line.startswith("fdcosim: error: --set "):
            argument, _, reason = line[len("fdcosim: error: --set "):].partition(": ")
            blamed.append((argument, reason))
    return blamed


def check_case(fdcosim, case, options, key):
    """`fdcosim check CASE --set ... --set KEY=BOUND` at each bound; an error
    names the option to blame (--set, --key or --bounds)."""
    own = [argument for k, _, argument in options["sets"] if k != key]
    for bound in options["bounds"]:
        setting = "%s=%s" % (key, study.toml_value(float(bound)))
        command = [fdcosim, "check", case]
        for argument in own + [setting]:
            command += ["--set", argument]
        result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if result.returncode == 0:
            continue
        blamed = blamed_sets(result.stdout)
        for argument, reason in blamed:
            if argument != setting:
                raise CalibrationError("--set %s: expected an override the case takes: %s" % (argument, reason))
        for argument, reason in blamed:
            if "unknown key" in reason or "not a key" in reason or "is not read" in reason:
                raise CalibrationError("--key %s: expected a key of the case %s: %s" % (key, case, reason))
            raise CalibrationError("--bounds %s: expected angles the case takes for %s: %s" % (
                options["bounds_text"], key, reason))
        lines = [l for l in result.stdout.splitlines() if l.strip()]
        raise CalibrationError("CASE %s: expected a case fdcosim check accepts with --set %s: %s" % (
            case, setting, " / ".join(lines[-3:])))


# ------------------------------------------------------------- the table

COLUMNS = ["run", "angle (deg)", "chosen by", "peak (N)", "at (mm)", "strain at peak (µε)", "wall (s)",
           "error"]
WIDTHS = [3, 11, len("tan ratio, to the bound"), 8, 7, 19, len("1000 (earlier)"), 9]  # rows printed as they come align


def number(value, form):
    return "-" if value is None else form % value


def row_cells(k, row, target):
    h = row["headline"]
    peak = h.get("peak_pull_force_N")
    at = h.get("leading_end_displacement_at_peak_m")
    strain = h.get("leading_end_strain_at_peak")
    return [str(k), "%.3f" % row["angle"], row["how"], number(peak, "%.0f"), number(None if at is None else 1e3 * at, "%.2f"),
            number(None if strain is None else 1e6 * strain, "%.0f"),
            "%.0f%s" % (row["wall_s"], "" if row["ran"] else " (earlier)"),
            number(None if peak is None else 100 * (peak / target - 1), "%+.2f %%")]


def text_table(rows, target):
    cells = [COLUMNS] + [row_cells(k, r, target) for k, r in enumerate(rows, 1)]
    widths = [max([WIDTHS[i]] + [len(c[i]) for c in cells]) for i in range(len(COLUMNS))]
    return ["  ".join(c[i].ljust(widths[i]) for i in range(len(COLUMNS))).rstrip() for c in cells]


def markdown_table(rows, target):
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    return lines + ["| " + " | ".join(row_cells(k, r, target)) + " |" for k, r in enumerate(rows, 1)]


# ------------------------------------------------------------- the outcome

def outcome(result, rows, options, key):
    """The closing lines: the matched angle, or why there is none."""
    target = options["target"]
    points, status = result["points"], result["status"]
    best = points[result["best"]]
    described = "%.3f deg: peak %.0f N (%+.2f %% of the target %.0f N)" % (
        best["angle"], best["force"], 100 * (best["force"] / target - 1), target)
    if status == "converged":
        return ["matched: %s %s, within %g %%" % (key, described, 100 * options["tolerance"])]
    if status == "not_bracketed":
        side = "upper" if points[0]["force"] < target else "lower"
        at_bound = [p for p in points if p["angle"] == options["bounds"][side == "upper"]][0]
        return ["not bracketed: the target %.0f N is %s the peak at the %s bound %.3f deg (%.0f N), so no "
                "angle within --bounds %g,%g meets it; the peaks measured: %s" % (
                    target, "above" if side == "upper" else "below", side, at_bound["angle"], at_bound["force"],
                    options["bounds"][0], options["bounds"][1],
                    ", ".join("%.3f deg %.0f N" % (p["angle"], p["force"]) for p in points))]
    lines = ["no run within %g %% of the target: %s" % (100 * options["tolerance"], (
        "the target lies between %.3f and %.3f deg, less than %g deg apart" % (
            result["bracket"][0]["angle"], result["bracket"][1]["angle"], MIN_BRACKET_DEG))
        if status == "bracket" else "--max-runs %d reached" % options["max_runs"])]
    if result["estimate"] is not None:
        lines.append("the target lies between %.3f deg (%.0f N) and %.3f deg (%.0f N); linear in tan(angle): "
                     "%.3f deg (not run)" % (result["bracket"][0]["angle"], result["bracket"][0]["force"],
                                            result["bracket"][1]["angle"], result["bracket"][1]["force"],
                                            result["estimate"]))
    lines.append("closest run: %s %s" % (key, described))
    return lines


def monotone_note(points):
    """A sentence when the peaks do not rise with the angle (the search assumes they do)."""
    ordered = sorted(points, key=lambda p: p["angle"])
    for a, b in zip(ordered, ordered[1:]):
        if b["force"] < a["force"]:
            return ("note: the peak fell from %.0f N at %.3f deg to %.0f N at %.3f deg: the scatter of the grains "
                    "is as large as the change between these angles, the search assumes a peak that rises "
                    "with the angle" % (a["force"], a["angle"], b["force"], b["angle"]))
    return None


def command_text(argv):
    """The command as typed: `fdcosim calibrate ...` without the launcher's --fdcosim."""
    shown, skip = [], False
    for k, a in enumerate(argv):
        if skip:
            skip = False
            continue
        if a == SOURCE_ARGV:
            skip = True
            continue
        shown.append(a)
    return "fdcosim calibrate " + shlex.join(shown)


def paste_comment(key, command, table, closing):
    return ["# %s from `fdcosim calibrate` (%s):" % (key, time.strftime("%Y-%m-%d")), "#   " + command] + \
        ["#   " + line for line in table] + ["# " + line for line in closing]


def write_outputs(out, state):
    """calibration.json (everything) and calibration.md (the table and the outcome)."""
    os.makedirs(out, exist_ok=True)
    tmp = os.path.join(out, "calibration.json.partial")
    with open(tmp, "w") as fh:
        json.dump(study.clean(state), fh, indent=2)
    os.replace(tmp, os.path.join(out, "calibration.json"))
    o = state["options"]
    lines = ["# Calibration of %s" % state["key"], "",
             "Case `%s`%s; target peak pull force **%.0f N**, tolerance %g %%, bounds %g–%g°, at most %d runs; "
             "start %.3f° (%s). Status: **%s**." % (
                 state["case_file"], "" if not state["set"] else " with " + ", ".join(
                     "`--set %s`" % a for a in state["set"]),
                 o["target"], 100 * o["tolerance"], o["bounds"][0], o["bounds"][1], o["max_runs"],
                 state["start"], state["start_from"], state["status"]), "",
             "    " + state["command"], ""]
    lines += markdown_table(state["rows"], o["target"]) + [""]
    lines += ["*chosen by*: how the search chose the angle (start; the tan-ratio tan a = tan a0 · target / peak0; the "
              "secant through the last two runs; regula falsi or Illinois inside the bracket). *wall*: the run's wall "
              "time, its packing included when it made one; *(earlier)*: run by an earlier invocation, not redone. "
              "Each run's folder: `runs/`.", ""]
    lines += ["- " + line for line in state["outcome"]] + [""]
    if state.get("set_line"):
        lines += ["Use it with:", "", "    " + state["set_line"], "",
                  "The comment to paste into the case:", "", "```toml"] + state["comment"] + ["```", ""]
    with open(os.path.join(out, "calibration.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")


# ------------------------------------------------------------- main

class Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        print("fdcosim calibrate: error: %s" % message, file=sys.stderr)
        sys.exit(1)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    parser = Parser(prog="fdcosim calibrate", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("case", help="a pull-out case: a folder holding case.toml, or a .toml file")
    parser.add_argument("--target-peak-force", required=True, help="the peak pull force to meet, N (e.g. 6800)")
    parser.add_argument("--key", default=DEFAULT_KEY, help="the case key of the angle, degrees (default %(default)s)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="an override of every run (fdcosim run --set); one of the --key sets the start angle")
    parser.add_argument("--tolerance", default="0.02", help="relative miss of the peak accepted (default %(default)s)")
    parser.add_argument("--bounds", default="15,45", help="LOWER,UPPER degrees searched (default %(default)s)")
    parser.add_argument("--max-runs", default="8", help="at most this many runs (default %(default)s)")
    parser.add_argument("--out", help="output folder (default results/calibrate-<case name>)")
    parser.add_argument("--stage-cache", help="passed to fdcosim run: where the stages are saved and reused")
    parser.add_argument(SOURCE_ARGV, default=None, help=argparse.SUPPRESS)  # the launcher passes itself
    args = parser.parse_args(argv)
    fdcosim = os.path.abspath(args.fdcosim) if args.fdcosim else study.default_fdcosim()
    key = args.key
    try:
        options = parse_options(args)
        case = os.path.abspath(args.case)
        root = read_case(case)
        scene = value_at(root, "dem.scene")
        if scene != "pullout":
            raise CalibrationError("CASE %s: expected a pull-out case ([dem] scene = \"pullout\"), not [dem] scene = "
                                   "%s (a triaxial case: fdcosim-calibrate)" % (args.case, study.toml_value(scene)))
        start, start_from = start_angle(root, options, key)
        check_case(fdcosim, case, options, key)
    except CalibrationError as error:
        print("fdcosim calibrate: error: %s; nothing was run" % error, file=sys.stderr)
        return 1
    name = value_at(root, "case.name") or os.path.splitext(os.path.basename(case_file_of(case)))[0]
    out = os.path.abspath(args.out or os.path.join("results", "calibrate-" + study.slug(str(name))))
    lower, upper = options["bounds"]
    if not lower <= start <= upper:
        start_from += ", outside --bounds: clamped to %g" % min(max(start, lower), upper)
        start = min(max(start, lower), upper)
    own = [argument for k, _, argument in options["sets"] if k != key]
    state = {"case": case, "case_file": case_file_of(case), "key": key, "set": own, "command": command_text(argv),
             "options": options, "start": round(start, ANGLE_DIGITS), "start_from": start_from, "status": "running",
             "rows": [], "outcome": [], "out": out}
    print("fdcosim calibrate: %s of %s to a peak pull force of %.0f N within %g %%, in %g-%g deg, at most %d runs "
          "(each about the case's run time, its packing included when the angle is new); start %.3f deg (%s); "
          "every bound checked (fdcosim check); output in %s" % (
              key, state["case_file"], options["target"], 100 * options["tolerance"], lower, upper,
              options["max_runs"], start, start_from, out), flush=True)

    runner = study.Study(argparse.Namespace(fdcosim=fdcosim, stage_cache=os.path.abspath(args.stage_cache)
                                            if args.stage_cache else None),
                         {"case": case, "case_file": state["case_file"]}, what="calibration")
    signal.signal(signal.SIGINT, runner.on_signal)
    signal.signal(signal.SIGTERM, runner.on_signal)
    digest = study.case_digest(state["case_file"])
    leaf = key.split(".")[-1]
    done_records = []
    header_shown = []

    def evaluate(angle, how):
        k = len(state["rows"]) + 1
        run = study.make_run("%s=%.3f" % (leaf, angle), None, own + ["%s=%s" % (key, study.toml_value(angle))],
                             digest, os.path.join(out, "runs", "%s-%.3f" % (leaf, angle)), case, state["case_file"])
        record = study.is_done(run)
        ran = record is None
        if record:
            print("[%d/≤%d] %s: done before with the same inputs, not rerun (%s)" % (
                k, options["max_runs"], run["variant"], run["folder"]), flush=True)
        else:
            record = runner.run_one(run, k, "≤%d" % options["max_runs"], 0, done_records)
        if record is None or runner.interrupted:
            raise RunFailed(os.path.join(run["folder"], study.LAUNCHER_LOG))
        peak = record["headline"].get("peak_pull_force_N")
        if peak is None:
            raise RunFailed(os.path.join(run["folder"], "summary.json") + " has no peak_pull_force_N")
        done_records.append(record)
        state["rows"].append({"angle": angle, "how": how, "folder": run["folder"], "ran": ran,
                              "wall_s": record["timings"]["wall_s"], "headline": record["headline"],
                              "stages": record["stages"]})
        table = text_table(state["rows"], options["target"])
        if not header_shown:
            print(table[0], flush=True)
            header_shown.append(True)
        print(table[-1], flush=True)
        write_outputs(out, state)
        return peak

    try:
        result = find_angle(evaluate, options["target"], start, options["bounds"], options["tolerance"],
                            options["max_runs"])
    except RunFailed as failure:
        state["status"] = "interrupted" if runner.interrupted else "failed"
        state["outcome"] = ["the run at the next angle %s: %s" % (state["status"], failure)]
        write_outputs(out, state)
        if runner.interrupted:
            print("fdcosim calibrate: interrupted; rerun the same command to resume (completed runs are kept)",
                  file=sys.stderr)
            return 130
        print("fdcosim calibrate: error: a run failed (%s); rerun the command to retry it" % failure, file=sys.stderr)
        return 1
    state["status"] = result["status"]
    state["result"] = result
    state["outcome"] = outcome(result, state["rows"], options, key)
    note = monotone_note(result["points"])
    if note:
        state["outcome"].append(note)
    if result["status"] != "not_bracketed":
        best = result["points"][result["best"]]
        state["matched_angle"] = best["angle"]
        state["set_line"] = " ".join("--set " + shlex.quote(a) for a in own + [
            "%s=%s" % (key, study.toml_value(best["angle"]))])
        state["comment"] = paste_comment(key, state["command"], text_table(state["rows"], options["target"]),
                                         state["outcome"])
    write_outputs(out, state)
    print("")
    print("\n".join(text_table(state["rows"], options["target"])))
    for line in state["outcome"]:
        print(line)
    if state.get("set_line"):
        print("use: %s" % state["set_line"])
        print("to paste into the case:")
        print("\n".join(state["comment"]))
    print("written: %s, %s" % (os.path.join(out, "calibration.md"), os.path.join(out, "calibration.json")))
    return 0 if result["status"] == "converged" else 2


if __name__ == "__main__":
    sys.exit(main())
