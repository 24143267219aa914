#!/usr/bin/env python3
"""A parametric speed-against-error study of a case (README "Studies",
docs/speed-vs-error.md).

usage: fdcosim study STUDY.toml [--out DIR] [--stage-cache DIR] [--check]
       tools/study.py STUDY.toml [--fdcosim PATH] [...]

The study file names a base case, a reference variant and the variants (a
list, or the product of named axes), each a table of `--set` overrides, and
the packing seeds every one of them runs with. Every run is
`fdcosim run CASE --set ... --out DIR/runs/VARIANT/seed-S`, so the stage
cache is shared: a variant that leaves the packing's sections alone reuses
the packing an earlier one made. Before anything runs, the file is validated
and every run's overrides are checked with `fdcosim check CASE --set ...`.

A run already done with the same inputs (the resolved overrides and the base
case file's bytes; its summary.json and its record study-run.json present)
is not rerun, so an interrupted study resumes where it stopped (a run folder
without a record is redone).

Writes into DIR (default results/study-NAME): study.md, study.csv (a row per
variant), runs.csv (a row per run), study.json (everything), pareto.png (the
error of the peak force against the cost) and curves.png (the mean
force-displacement curves).
"""
import argparse
import csv
import ctypes
import hashlib
import itertools
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import study_analysis as analysis  # noqa: E402

RECORD = "study-run.json"
LAUNCHER_LOG = "launcher.log"
TOLERANCES = (0.05, 0.02)

# The headline numbers of a run: (name, label, unit scale, unit) read from
# the summary.json of tools/pullout_report.py (write_report).
HEADLINE = [
    ("peak_pull_force_N", "peak pull force", 1e-3, "kN"),
    ("leading_end_displacement_at_peak_m", "leading-end displacement at the peak", 1e3, "mm"),
    ("leading_end_strain_at_peak", "leading-end strain at the peak", 1e6, "µε"),
    ("front_mid_strain_ratio", "front/mid strain ratio", 1.0, ""),
]
# What the cheapest variant within a tolerance must match.
TOLERANCE_ON = ("peak_pull_force_N", "leading_end_strain_at_peak")
# The costs and counts of a run (from the launcher's output and the logs).
COSTS = ["wall_s", "stage_s", "run_s", "cost_s"]
COUNTS = ["particles", "coupling_steps", "fe_substeps"]


class StudyError(Exception):
    pass


# ------------------------------------------------------------- the study file

def toml_value(value):
    """`value` as TOML text (the VALUE of a --set)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join("%s = %s" % (k, toml_value(v)) for k, v in value.items()) + "}"
    return json.dumps(str(value))


BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+(\.[A-Za-z0-9_-]+)*$")


class StudyFile:
    """Reads a study file, naming the file, the key, the value and what was
    expected in every error (as the case reader does)."""

    def __init__(self, path):
        self.path = path
        self.display = os.path.relpath(path) if not os.path.relpath(path).startswith("..") else path
        try:
            with open(path, "rb") as fh:
                self.root = tomllib.load(fh)
        except FileNotFoundError:
            raise StudyError("%s: no such study file" % path)
        except tomllib.TOMLDecodeError as error:
            raise StudyError("%s: not valid TOML: %s" % (self.display, error))

    def fail(self, key, value, expected):
        raise StudyError("%s: %s = %s: expected %s" % (self.display, key, toml_value(value), expected))

    def finish(self, table, where, allowed):
        """An unknown key of `table` (at dotted `where`) is an error naming it."""
        for key, value in table.items():
            if key not in allowed:
                raise StudyError("%s: unknown key %s = %s: not a key of [%s] (expected one of: %s)" % (
                    self.display, (where + "." if where else "") + key, toml_value(value), where or "top level",
                    ", ".join(allowed)))

    def table(self, parent, key, where, required=False):
        value = parent.get(key)
        if value is None:
            if required:
                raise StudyError("%s: missing required table [%s]" % (self.display, dotted(where, key)))
            return None
        if not isinstance(value, dict):
            self.fail(dotted(where, key), value, "a table")
        return value

    def text(self, table, key, where, default=None, required=False, doc=""):
        value = table.get(key)
        if value is None:
            if required:
                raise StudyError("%s: missing required key %s: expected a string (%s)" % (
                    self.display, dotted(where, key), doc))
            return default
        if not isinstance(value, str) or not value:
            self.fail(dotted(where, key), value, "a non-empty string (%s)" % doc)
        return value

    def case(self, table, where, required=False):
        """The case a table names (key `case`, relative to the study file) as
        (CASE as given to fdcosim run, its case.toml); (None, None) if absent."""
        text = self.text(table, "case", where, required=required,
                         doc="a case folder or its .toml, relative to the study file")
        if text is None:
            return None, None
        case = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(self.path)), text))
        case_file = os.path.join(case, "case.toml") if os.path.isdir(case) else case
        if not os.path.isfile(case_file):
            self.fail(dotted(where, "case"), text,
                      "a case folder holding case.toml, or a .toml file (%s is not there)" % case_file)
        return case, case_file

    def overrides(self, table, key, where):
        """A table of --set overrides, as {dotted key: value}: a nested table
        (`set = { coupling.scheme = "serial" }`) reads as its dotted keys."""
        value = table.get(key, {})
        if not isinstance(value, dict):
            self.fail(dotted(where, key), value, "a table of --set overrides, e.g. { \"coupling.scheme\" = \"parallel\" }")
        flat = {}
        for name, v in flatten(value):
            path = dotted(dotted(where, key), name)
            if not BARE_KEY.match(name):
                self.fail(path, v, "a key that is a dotted path of case keys such as coupling.scheme")
            self.check_value(path, v)
            if name == "dem.packing.seed":
                self.fail(path, v, "no seed here: the study's seeds are [study] seeds = [...]")
            flat[name] = v
        return flat

    def check_value(self, path, value):
        if isinstance(value, (bool, int, float, str)):
            return
        if isinstance(value, list) and all(isinstance(v, (bool, int, float, str, list)) for v in value):
            return
        self.fail(path, value, "a TOML value a --set takes: a number, a string, a boolean or an array")


def dotted(where, key):
    return where + "." + key if where else key


def flatten(table, prefix=""):
    for key, value in table.items():
        name = prefix + key
        if isinstance(value, dict):
            yield from flatten(value, name + ".")
        else:
            yield name, value


def short_value(value):
    return value if isinstance(value, str) else toml_value(value)


def load_study(path):
    """The study of a file: its name, base case, seeds, the overrides common
    to every run, the reference and the variants."""
    f = StudyFile(path)
    f.finish(f.root, "", ["study", "reference", "variants", "axes"])
    study = f.table(f.root, "study", "", required=True)
    f.finish(study, "study", ["name", "case", "description", "seeds", "set"])
    name = f.text(study, "name", "study", os.path.splitext(os.path.basename(path))[0], doc="the study's name")
    if not re.match(r"^[A-Za-z0-9_.-]+$", name):
        f.fail("study.name", name, "a name of letters, digits, '.', '_' and '-' (it names the output folder)")
    case, case_file = f.case(study, "study", required=True)
    seeds = study.get("seeds", [1])
    if (not isinstance(seeds, list) or not seeds or
            not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds) or
            len(set(seeds)) != len(seeds)):
        f.fail("study.seeds", seeds, "a non-empty array of distinct integers >= 0 (the packing seeds, "
               "each applied as --set dem.packing.seed=S)")
    common = f.overrides(study, "set", "study")

    reference_table = f.table(f.root, "reference", "") or {}
    f.finish(reference_table, "reference", ["name", "case", "set"])
    reference = {"name": f.text(reference_table, "name", "reference", "reference", doc="the reference's name"),
                 "set": f.overrides(reference_table, "set", "reference")}
    reference["case"], reference["case_file"] = f.case(reference_table, "reference")

    variants = []
    listed = f.root.get("variants", [])
    if not isinstance(listed, list) or not all(isinstance(v, dict) for v in listed):
        f.fail("variants", listed, "an array of tables [[variants]], each with name and set")
    for k, table in enumerate(listed):
        where = "variants[%d]" % k
        f.finish(table, where, ["name", "case", "set"])
        variants.append({"name": f.text(table, "name", where, required=True, doc="the variant's name"),
                         "set": f.overrides(table, "set", where)})
        variants[-1]["case"], variants[-1]["case_file"] = f.case(table, where)
    axes = f.table(f.root, "axes", "") or {}
    product = []
    for axis, table in axes.items():
        where = "axes." + axis
        if not isinstance(table, dict):
            f.fail(where, table, "a table with key and values")
        f.finish(table, where, ["key", "values"])
        key = f.text(table, "key", where, required=True, doc="the dotted case key this axis varies")
        if not BARE_KEY.match(key):
            f.fail(where + ".key", key, "a dotted path of case keys such as coupling.scheme")
        if key == "dem.packing.seed":
            f.fail(where + ".key", key, "another key: the study's seeds are [study] seeds = [...]")
        values = table.get("values")
        if not isinstance(values, list) or not values:
            f.fail(where + ".values", values, "a non-empty array of the values the axis takes")
        for v in values:
            f.check_value(where + ".values", v)
        product.append((axis, key, values))
    if product:
        for combination in itertools.product(*[[(axis, key, v) for v in values] for axis, key, values in product]):
            variants.append({"name": ",".join("%s=%s" % (axis, short_value(v)) for axis, _, v in combination),
                             "set": {key: v for _, key, v in combination}, "case": None, "case_file": None})
    if not variants:
        raise StudyError("%s: no variants: expected [[variants]] tables (name, set) or [axes.NAME] tables "
                         "(key, values)" % f.display)
    names = [reference["name"]] + [v["name"] for v in variants]
    for n in names:
        if names.count(n) > 1:
            raise StudyError("%s: the name \"%s\" is given to more than one variant (the reference's included)"
                             % (f.display, n))
    for v in [reference] + variants:  # a variant without its own case runs the base case
        if v["case"] is None:
            v["case"], v["case_file"] = case, case_file
    return {"file": os.path.abspath(path), "display": f.display, "name": name, "case": case, "case_file": case_file,
            "description": study.get("description", ""), "seeds": seeds, "common": common,
            "reference": reference, "variants": variants}


def resolved_set(study, variant):
    """The overrides of a variant as run: the study's common ones, then its own."""
    merged = dict(study["common"])
    merged.update(variant["set"])
    return merged


def arguments_of(study, variant, seed):
    """The --set arguments of one run, in order, the seed last."""
    return ["%s=%s" % (k, toml_value(v)) for k, v in resolved_set(study, variant).items()] + \
        ["dem.packing.seed=%d" % seed]


def slug(text):
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("_") or "variant"


def case_digest(case_file):
    """The SHA-256 of the base case file's bytes: a run's inputs with its overrides."""
    with open(case_file, "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()


def make_run(variant, seed, arguments, digest, folder, case, case_file):
    """One run of `fdcosim run CASE --set ARGUMENTS --out FOLDER`, as Study.run_one
    and is_done take it; `seed` names it (None: the case's own, not in its
    label). Its inputs are the case file's digest (case_digest) and the
    --set arguments, in any order."""
    inputs = json.dumps({"case_sha256": digest, "set": sorted(arguments)}, sort_keys=True)
    return {"variant": variant, "seed": seed, "arguments": arguments, "case": case, "case_file": case_file,
            "inputs_hash": hashlib.sha256(inputs.encode()).hexdigest()[:16], "folder": folder}


def run_label(run):
    """"VARIANT, seed S", or the variant alone for a run with the case's seed."""
    return run["variant"] if run["seed"] is None else "%s, seed %d" % (run["variant"], run["seed"])


def plan_runs(study, out):
    """The runs of the study: one per distinct (overrides, seed), in the
    order reference, then each variant, each over the seeds. A variant whose
    overrides are another's (the reference's too) shares its runs."""
    runs, by_arguments = [], {}
    for variant in [study["reference"]] + study["variants"]:
        variant["runs"] = []
        digest = case_digest(variant["case_file"])
        for seed in study["seeds"]:
            arguments = arguments_of(study, variant, seed)
            key = (variant["case_file"],) + tuple(sorted(arguments))
            if key not in by_arguments:
                run = make_run(variant["name"], seed, arguments, digest,
                               os.path.join(out, "runs", slug(variant["name"]), "seed-%d" % seed),
                               variant["case"], variant["case_file"])
                by_arguments[key] = run
                runs.append(run)
            variant["runs"].append(by_arguments[key])
    return runs


# ------------------------------------------------------------- running

LIBC = ctypes.CDLL(None, use_errno=True)
PR_SET_PDEATHSIG = 1


def die_with_parent():
    """In the child before exec: SIGTERM it when the study process dies
    (PR_SET_PDEATHSIG), however it dies; the launcher then stops its own
    children, so a killed study leaves no run behind."""
    LIBC.prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM))


def check_runs(fdcosim, study, runs):
    """`fdcosim check CASE --set ...` for every run; the failures as
    (run, lines naming what is wrong)."""
    failures = []
    for run in runs:
        command = [fdcosim, "check", run["case"]]
        for argument in run["arguments"]:
            command += ["--set", argument]
        result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if result.returncode != 0:
            lines = [l for l in result.stdout.splitlines() if "error" in l or "not valid" in l or "not built" in l]
            failures.append((run, lines or result.stdout.splitlines()[-3:]))
    return failures


STAGE_RUNNING = re.compile(r"^fdcosim: stage (\S+): running (\S+) \(key ([0-9a-f]+)")
STAGE_REUSING = re.compile(r"^fdcosim: stage (\S+): reusing (.+) \(inputs unchanged, key ([0-9a-f]+)")
STAGE_SAVED = re.compile(r"^fdcosim: stage (\S+): saved in ")
MAIN_RUN = re.compile(r"^fdcosim: (coupled|solo) run of ")
RUN_COMPLETE = re.compile(r"^fdcosim: run complete in ([0-9.eE+-]+) s")
PROGRESS = re.compile(r"^step \d+/\d+ ")
PROGRESS_ETA = re.compile(r"ETA (\d+) s")


class LauncherOutput:
    """What the launcher's lines say about a run, with the time each came."""

    def __init__(self, start):
        self.start = start
        self.stages = {}          # name -> {"status": made/reused, "key", "made_s"}
        self.current_stage = None
        self.main_start = None    # when the main run began
        self.main_end = None      # when it said "run complete"
        self.eta = None           # the run's own ETA from its last progress line
        self.progress = None

    def take(self, line, now):
        m = STAGE_RUNNING.match(line)
        if m:
            self.stages[m.group(1)] = {"status": "made", "key": m.group(3), "made_s": None, "began": now - self.start}
            self.current_stage = m.group(1)
            return "stage"
        m = STAGE_REUSING.match(line)
        if m:
            self.stages[m.group(1)] = {"status": "reused", "key": m.group(3), "made_s": None}
            return "stage"
        if STAGE_SAVED.match(line):
            self.current_stage = None
            return "stage"
        m = RUN_COMPLETE.match(line)
        if m:
            if self.current_stage:
                self.stages[self.current_stage]["made_s"] = float(m.group(1))
            elif self.main_start is not None:
                self.main_end = now
            return "done"
        if MAIN_RUN.match(line):
            self.main_start = now
            return "main"
        if PROGRESS.match(line):
            self.progress = line
            e = PROGRESS_ETA.search(line)
            self.eta = (float(e.group(1)), now) if e else None
            return "progress"
        return None


def log_numbers(folder):
    """Particles, coupling steps and FE substeps from the run's logs (the
    DEM's "packing ...: N particles", the coupler's "coupling dt = ... FE
    subcycles N), M steps", its dt changes and its "run complete: M steps")."""
    numbers = {"particles": None, "coupling_steps": None, "fe_subcycles": None, "fe_substeps": None,
               "coupling_dt_s": None, "scheme": None}

    def lines(name):
        try:
            with open(os.path.join(folder, "logs", name), errors="replace") as fh:
                return fh.read().splitlines()
        except FileNotFoundError:
            return []

    for line in lines("dem.log"):
        m = re.search(r"packing .*: (\d+) particles", line)
        if m:
            numbers["particles"] = int(m.group(1))
    segments, total = [], None  # (from step, FE subcycles)
    for line in lines("coupler.log"):
        m = re.search(r"coupling dt = (\S+) s \((\w+) scheme, FE subcycles (\d+)\), (\d+) steps", line)
        if m:
            numbers["coupling_dt_s"], numbers["scheme"] = float(m.group(1)), m.group(2)
            segments, total = [(0, int(m.group(3)))], int(m.group(4))
        m = re.search(r"coupling dt (\S+) s from step (\d+) \(FE subcycles (\d+), (\d+) steps\)", line)
        if m:
            segments.append((int(m.group(2)), int(m.group(3))))
            total = int(m.group(4))
        m = re.search(r"run complete: (\d+) steps in", line)
        if m:
            total = int(m.group(1))
    if segments and total is not None:
        numbers["coupling_steps"] = total
        numbers["fe_subcycles"] = segments[-1][1]
        bounds = [s for s, _ in segments] + [total]
        numbers["fe_substeps"] = sum(sub * max(0, bounds[k + 1] - bounds[k]) for k, (_, sub) in enumerate(segments))
    return numbers


def headline_of(summary):
    """The headline numbers of a summary.json, flat: the HEADLINE ones and
    the initial pressures as initial_pressure_<zone>_<location>_Pa."""
    h = {k: summary.get(k) for k, _, _, _ in HEADLINE if k in summary}
    normal = summary.get("normal_force_on_pipe_N") or {}
    for when in ("pull_start", "at_peak"):
        if when in normal:
            h["pipe_normal_force_%s_N" % when] = normal[when]
    if summary.get("front_to_mid_strain"):
        h["front_mid_strain_ratio"] = summary["front_to_mid_strain"].get("ratio")
    for zone, values in (summary.get("initial_pressures_Pa") or {}).items():
        for location, value in values.items():
            h["initial_pressure_%s_%s_Pa" % (zone, location)] = value
    return {k: (None if v is None or (isinstance(v, float) and not math.isfinite(v)) else v) for k, v in h.items()}


def is_done(run):
    """The run's record, if the run completed with the same inputs."""
    try:
        with open(os.path.join(run["folder"], RECORD)) as fh:
            record = json.load(fh)
    except (FileNotFoundError, json.JSONDecodeError):
        return None
    if record.get("inputs_hash") != run["inputs_hash"] or not os.path.isfile(os.path.join(run["folder"], "summary.json")):
        return None
    return record


def duration(seconds):
    if seconds is None or not math.isfinite(seconds):
        return "?"
    seconds = int(round(seconds))
    if seconds < 60:
        return "%d s" % seconds
    if seconds < 3600:
        return "%d min %02d s" % (seconds // 60, seconds % 60)
    return "%d h %02d min" % (seconds // 3600, seconds % 3600 // 60)


class Study:
    """Runs the runs of make_run through `fdcosim run`: `args` has fdcosim
    (the launcher) and stage_cache (None: the launcher's default), `study`
    case (CASE as given to fdcosim run) and case_file; `what` names the ETA
    ("study ETA")."""

    def __init__(self, args, study, what="study"):
        self.args = args
        self.study = study
        self.what = what
        self.live = sys.stdout.isatty()
        self.process = None
        self.interrupted = False
        self.wall_times = []   # of the runs made by this invocation

    def say(self, text, transient=False):
        """A line; a transient one (a progress line) is overwritten by the
        next on a terminal, and printed as a line elsewhere."""
        if self.live:
            sys.stdout.write("\r\033[K" + text + ("" if transient else "\n"))
        else:
            sys.stdout.write(text + "\n")
        sys.stdout.flush()

    def on_signal(self, number, frame):
        self.interrupted = True
        if self.process and self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)

    def estimate(self, done_records):
        """Seconds per run: the mean wall time of the runs made so far (by
        this invocation, else by earlier ones of this study)."""
        times = self.wall_times or [r["timings"]["wall_s"] for r in done_records if r.get("timings")]
        return sum(times) / len(times) if times else None

    def eta(self, per_run, pending_after, output, now):
        """Seconds left in the study: the current run's (its own ETA, else
        the estimate less its time so far), then `per_run` for each run
        after it; before any run completed, the current run's whole time
        (so far plus its ETA) stands for per_run."""
        current = None
        if output.eta is not None:
            eta, at = output.eta
            current = max(0.0, eta - (now - at))
        elif per_run is not None:
            current = max(0.0, per_run - (now - output.start))
        if current is None:
            return None
        if per_run is None:
            per_run = (now - output.start) + current
        return current + per_run * pending_after

    def run_one(self, run, k, n, pending_after, done_records):
        folder = run["folder"]
        if os.path.exists(folder):
            shutil.rmtree(folder)  # an earlier incomplete run, or one with other inputs
        os.makedirs(folder)
        command = [self.args.fdcosim, "run", run["case"], "--out", folder]
        for argument in run["arguments"]:
            command += ["--set", argument]
        if self.args.stage_cache:
            command += ["--stage-cache", self.args.stage_cache]
        tag = "[%d/%s] %s" % (k, n, run_label(run))
        per_run = self.estimate(done_records)
        self.say("%s: running (%s)%s" % (tag, " ".join("--set " + a for a in run["arguments"]),
                                         "" if per_run is None else "; %s ETA %s" % (self.what, duration(
                                             per_run * (pending_after + 1)))))
        start = time.monotonic()
        output = LauncherOutput(start)
        tail = []
        with open(os.path.join(folder, LAUNCHER_LOG), "w", buffering=1) as log:  # line by line: tail -f shows it
            log.write(" ".join(command) + "\n")
            self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                            bufsize=1, preexec_fn=die_with_parent, errors="replace")
            for line in self.process.stdout:
                now = time.monotonic()
                line = line.rstrip("\n").split("\r")[-1]
                log.write(line + "\n")
                tail = (tail + [line])[-15:]
                what = output.take(line, now)
                if what == "stage":
                    self.say("  " + line)
                elif what == "progress":
                    self.say("%s | %s | %s ETA %s" % (tag, line, self.what,
                                                      duration(self.eta(per_run, pending_after, output, now))),
                             transient=True)
            status = self.process.wait()
        self.process = None
        end = time.monotonic()
        if status != 0 or self.interrupted:
            self.say("%s: %s (exit %d); its output: %s" % (tag, "interrupted" if self.interrupted else "failed",
                                                           status, os.path.join(folder, LAUNCHER_LOG)))
            if not self.interrupted:
                for line in tail:
                    self.say("    " + line)
            return None
        summary_file = os.path.join(folder, "summary.json")
        if not os.path.isfile(summary_file):
            # A case whose [report] command writes no summary.json: write the pull-out report here.
            import pullout_report
            pullout_report.write_report(folder, run["variant"], end - start)
        with open(summary_file) as fh:
            summary = json.load(fh)
        main_start = output.main_start if output.main_start is not None else start
        main_end = output.main_end if output.main_end is not None else end
        record = {
            "variant": run["variant"], "seed": run["seed"], "arguments": run["arguments"],
            "inputs_hash": run["inputs_hash"], "base_case": run["case_file"],
            "timings": {"wall_s": end - start, "stage_s": main_start - start, "run_s": main_end - main_start,
                        "report_s": end - main_end},
            "stages": {name: {k: v for k, v in s.items() if k != "began"} for name, s in output.stages.items()},
            **log_numbers(folder),
            "headline": headline_of(summary),
        }
        tmp = os.path.join(folder, RECORD + ".partial")
        with open(tmp, "w") as fh:
            json.dump(record, fh, indent=2)
        os.replace(tmp, os.path.join(folder, RECORD))  # the marker: written last, at once
        self.wall_times.append(record["timings"]["wall_s"])
        stages = ", ".join("%s %s" % (name, s["status"]) for name, s in record["stages"].items()) or "no stages"
        peak = record["headline"].get("peak_pull_force_N")
        self.say("%s: done in %s (stages %s: %s; run %s)%s" % (
            tag, duration(record["timings"]["wall_s"]), duration(record["timings"]["stage_s"]), stages,
            duration(record["timings"]["run_s"]), "" if peak is None else "; peak %.4g N" % peak))
        return record

    def run_all(self, runs):
        n = len(runs)
        records, done_records = {}, []
        pending = []
        for k, run in enumerate(runs, 1):
            record = is_done(run)
            if record:
                records[id(run)] = record
                done_records.append(record)
                self.say("[%d/%d] %s: done before with the same inputs, not rerun (%s)" % (
                    k, n, run_label(run), run["folder"]))
            else:
                pending.append((k, run))
        failed = []
        for position, (k, run) in enumerate(pending):
            if self.interrupted:
                break
            record = self.run_one(run, k, n, len(pending) - position - 1, done_records)
            if record:
                records[id(run)] = record
                done_records.append(record)
            elif not self.interrupted:
                failed.append(run)
        return records, failed


# ------------------------------------------------------------- analysis

def stage_costs(records):
    """Seconds each stage (by key) took when it was made, over all records."""
    made = {}
    for r in records:
        for s in r.get("stages", {}).values():
            if s.get("status") == "made" and s.get("made_s") is not None:
                made[s["key"]] = s["made_s"]
    return made


def cost_of(record, made):
    """The run's wall time as if it had made its stages itself: a reused
    stage costs what it took when it was made (when this study made it)."""
    extra = sum(made.get(s["key"], 0.0) for s in record.get("stages", {}).values() if s.get("status") == "reused")
    return record["timings"]["wall_s"] + extra


def load_curve(folder):
    import pullout_report
    series = pullout_report.load_run(folder)[0]
    return analysis.pull_branch(series["displacement"], series["force"])


def analyse(study, records_of):
    """Per variant (the reference first): its runs, the mean and spread of
    every number over the seeds, its errors against the reference, the
    curve comparison; then the Pareto front and the cheapest variants."""
    all_records = [r for rs in records_of.values() for r in rs]
    made = stage_costs(all_records)
    variants = [study["reference"]] + study["variants"]
    for record in all_records:
        record["timings"]["cost_s"] = cost_of(record, made)
    curves = {}
    branches = []
    for v in variants:
        curves[v["name"]] = [load_curve(os.path.dirname(r["_file"])) for r in records_of[v["name"]]]
        branches += curves[v["name"]]
    grid = analysis.common_grid(branches) if branches else None
    rows = []
    for v in variants:
        records = records_of[v["name"]]
        stats = {}
        for name in COSTS:
            stats[name] = analysis.mean_spread([r["timings"][name] for r in records])
        for name in COUNTS:
            stats[name] = analysis.mean_spread([r.get(name) for r in records])
        keys = sorted({k for r in records for k in r["headline"]}, key=headline_order)
        for name in keys:
            stats[name] = analysis.mean_spread([r["headline"].get(name) for r in records])
        row = {"name": v["name"], "set": resolved_set(study, v), "own_set": v["set"], "records": records, "stats": stats,
               "case_file": v["case_file"] if v["case_file"] != study["case_file"] else None,
               "stages": stage_summary(records)}
        if records and grid is not None:
            on_grid = [analysis.on_grid(b, grid) for b in curves[v["name"]]]
            row["curve"] = analysis.curves_mean_spread(on_grid)
        rows.append(row)
    reference = rows[0]
    ref_peak = reference["stats"].get("peak_pull_force_N", (float("nan"),))[0]
    for row in rows:
        row["errors"] = {}
        if not row["records"] or not reference["records"]:
            continue
        for name, (mean, spread, n) in row["stats"].items():
            if name in COSTS or name in COUNTS:
                continue
            ref = reference["stats"].get(name)
            if ref:
                row["errors"][name] = analysis.compare(mean, spread, ref[0], ref[1])
        if "curve" in row and math.isfinite(ref_peak) and ref_peak != 0:
            row["curve_comparison"] = analysis.curve_comparison(row["curve"][0], row["curve"][1],
                                                                reference["curve"][0], reference["curve"][1], ref_peak)
    ran = [row for row in rows if row["records"] and row["errors"]]
    points = [(row["stats"]["cost_s"][0], abs(row["errors"].get("peak_pull_force_N", {}).get("relative") or 0.0))
              for row in ran]
    pareto = [ran[i]["name"] for i in analysis.pareto_front(points)]
    cheapest = {}
    for tolerance in TOLERANCES:
        candidates = [{"name": row["name"], "cost": row["stats"]["cost_s"][0],
                       "comparisons": [row["errors"].get(k, {"significant": None}) for k in TOLERANCE_ON]}
                      for row in ran]
        best = analysis.cheapest_within(candidates, tolerance)
        cheapest["%g%%" % (100 * tolerance)] = best["name"] if best else None
    return {"rows": rows, "grid": grid, "pareto": pareto, "cheapest": cheapest, "stage_made_s": made}


def headline_order(name):
    order = [k for k, _, _, _ in HEADLINE]
    return (order.index(name) if name in order else len(order), name)


def stage_summary(records):
    """"made" / "reused" / "made 1 of 2" per stage over the records."""
    out = {}
    names = sorted({n for r in records for n in r.get("stages", {})})
    for name in names:
        made = sum(1 for r in records if r["stages"].get(name, {}).get("status") == "made")
        out[name] = "made" if made == len(records) else "reused" if made == 0 else "made %d of %d" % (made, len(records))
    return out


# ------------------------------------------------------------- outputs

def clean(value):
    """JSON-safe: NaN and inf as null, tuples as lists, arrays as lists."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items() if not k.startswith("_")}
    if isinstance(value, (list, tuple)):
        return [clean(v) for v in value]
    if isinstance(value, np.ndarray):
        return clean(value.tolist())
    if isinstance(value, np.generic):
        return clean(value.item())
    return value


def stat_dict(stat):
    mean, spread, n = stat
    return {"mean": mean, "spread": spread, "n": n}


def failure_of(run):
    """Why a run failed, in the words of its launcher's log: the last line
    that names an error (the launcher quotes the failing process's message),
    or None if the log names none."""
    try:
        with open(os.path.join(run["folder"], LAUNCHER_LOG), errors="replace") as fh:
            lines = [l.strip() for l in fh if "error" in l.lower()]
    except FileNotFoundError:
        return None
    return lines[-1] if lines else None


def write_json(out, study, result, failed):
    kind = analysis.spread_kind(len(study["seeds"]))
    doc = {
        "study": study["name"], "file": study["file"], "base_case": study["case_file"],
        "description": study["description"], "seeds": study["seeds"], "common_set": study["common"],
        "spread": kind,
        "significance": "|mean_v - mean_ref| > spread_v + spread_ref",
        "within_tolerance": "not significant, or significant and |relative error| <= tolerance, on " +
                            " and ".join(TOLERANCE_ON),
        "cost": "wall time of the run, plus the time its reused stages took when this study made them",
        "reference": study["reference"]["name"],
        "variants": [],
        "pareto": result["pareto"], "cheapest_within": result["cheapest"],
        "failed_runs": [{"variant": r["variant"], "seed": r["seed"], "folder": r["folder"], "error": failure_of(r)}
                        for r in failed],
        "curve_grid_displacement_m": result["grid"],
    }
    for row in result["rows"]:
        doc["variants"].append({
            "name": row["name"], "case": row["case_file"] or study["case_file"], "set": row["set"],
            "is_reference": row is result["rows"][0],
            "stages": row["stages"],
            "stats": {k: stat_dict(v) for k, v in row["stats"].items()},
            "errors": row.get("errors", {}),
            "curve": None if "curve" not in row else {"mean_force_N": row["curve"][0], "spread_N": row["curve"][1],
                                                      **row.get("curve_comparison", {})},
            "runs": row["records"],
        })
    with open(os.path.join(out, "study.json"), "w") as fh:
        json.dump(clean(doc), fh, indent=2)


def overrides_text(row, own=False):
    """The overrides of a variant as run, or (own) without the study's common ones."""
    overrides = row["own_set"] if own else row["set"]
    text = ", ".join("%s=%s" % (k, toml_value(v)) for k, v in overrides.items())
    if row.get("case_file"):  # a variant of another case than the study's
        where = os.path.relpath(row["case_file"])
        return "case %s%s" % (where if not where.startswith("..") else row["case_file"], ", " + text if text else "")
    return text or "(the base case)"


def fmt(value, digits=4, scale=1.0):
    """`digits` significant digits, without an exponent for a large number."""
    if value is None or not math.isfinite(value):
        return "-"
    v = value * scale
    return "%.0f" % v if abs(v) >= 10 ** (digits - 1) else "%.*g" % (digits, v)


def pct(comparison):
    if not comparison or comparison.get("relative") is None:
        return "-"
    return "%+.2f %%" % (100 * comparison["relative"])


def significance(comparison):
    if not comparison or comparison.get("significant") is None:
        return "-"
    return "yes" if comparison["significant"] else "no"


def headline_keys(rows):
    """The headline numbers some run of `rows` has a value of, in HEADLINE's order."""
    return sorted({k for row in rows for r in row["records"] for k, v in r["headline"].items() if v is not None},
                  key=headline_order)


def write_csv(out, result):
    headline = headline_keys(result["rows"])
    with open(os.path.join(out, "study.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        header = ["variant", "overrides", "seeds_run", "stages"]
        for k in COUNTS + COSTS:
            header += [k + "_mean", k + "_spread"]
        for k in headline:
            header += [k + "_mean", k + "_spread", k + "_error", k + "_relative_error", k + "_significant"]
        header += ["curve_rms_relative", "curve_scatter_rms_relative", "curve_significant"]
        w.writerow(header)
        for row in result["rows"]:
            line = [row["name"], overrides_text(row), len(row["records"]),
                    "; ".join("%s %s" % kv for kv in row["stages"].items())]
            for k in COUNTS + COSTS:
                mean, spread, _ = row["stats"][k]
                line += [clean(mean), clean(spread)]
            for k in headline:
                mean, spread, _ = row["stats"].get(k, (float("nan"), float("nan"), 0))
                e = row.get("errors", {}).get(k, {})
                line += [clean(mean), clean(spread), clean(e.get("difference")), clean(e.get("relative")),
                         e.get("significant")]
            c = row.get("curve_comparison", {})
            line += [c.get("rms_relative"), c.get("scatter_rms_relative"), c.get("significant")]
            w.writerow(["" if v is None else v for v in line])
    with open(os.path.join(out, "runs.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        keys = headline_keys(result["rows"])
        w.writerow(["variant", "seed", "folder", "set", "wall_s", "stage_s", "run_s", "report_s", "cost_s", "stages",
                    "particles", "coupling_steps", "fe_subcycles", "fe_substeps", "coupling_dt_s"] + keys)
        for row in result["rows"]:
            for r in row["records"]:
                t = r["timings"]
                w.writerow([row["name"], r["seed"], os.path.dirname(r["_file"]), " ".join(r["arguments"]),
                            t["wall_s"], t["stage_s"], t["run_s"], t["report_s"], t["cost_s"],
                            "; ".join("%s %s" % (n, s["status"]) for n, s in r["stages"].items()),
                            r.get("particles"), r.get("coupling_steps"), r.get("fe_subcycles"), r.get("fe_substeps"),
                            r.get("coupling_dt_s")] + [r["headline"].get(k) for k in keys])


def write_markdown(out, study, result, failed):
    kind = analysis.spread_kind(len(study["seeds"]))
    rows = result["rows"]
    ref = rows[0]
    lines = ["# Study %s" % study["name"], ""]
    if study["description"]:
        lines += [study["description"], ""]
    lines += ["Base case `%s`, seeds %s (applied as `--set dem.packing.seed=S`)%s. Spread over the seeds: %s. "
              "Reference: **%s**." % (
                  study["case_file"], ", ".join(str(s) for s in study["seeds"]),
                  "; every run also has " + ", ".join("`--set %s=%s`" % (k, toml_value(v))
                                                      for k, v in study["common"].items())
                  if study["common"] else "", kind, ref["name"]), "",
              "Overrides: each variant's own (the study's common ones above apply to every run). "
              "An error is *significant* when |mean − mean_ref| > spread + spread_ref. Wall times are the "
              "means over the seeds; *stage* is from the launcher's start to the main run's (the --set check and "
              "making or reusing the stages), *run* the main run; *cost* is the whole wall time with a reused "
              "stage counted at what it took when this study made it (the cost of the variant on its own). "
              "The curve RMS is the RMS difference of the mean force–displacement curves over the pull, on a "
              "common displacement grid, relative to the reference's peak force.", "",
              "| variant | overrides | particles | steps | FE substeps | stage (s) | run (s) | cost (s) | "
              "peak (kN) | peak error | sig. | strain at peak (µε) | strain error | sig. | curve RMS | sig. |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        s, e = row["stats"], row.get("errors", {})
        if not row["records"]:
            lines.append("| %s | %s | no completed run |%s" % (row["name"], overrides_text(row, own=True), " |" * 13))
            continue
        peak = s.get("peak_pull_force_N", (float("nan"), float("nan"), 0))
        strain = s.get("leading_end_strain_at_peak", (float("nan"), float("nan"), 0))
        stages = ", ".join(row["stages"].values())
        curve = row.get("curve_comparison")
        is_ref = row is ref
        lines.append("| %s | %s | %s | %s | %s | %s%s | %s | %s | %s ± %s | %s | %s | %s ± %s | %s | %s | %s | %s |" % (
            ("**%s** (reference)" % row["name"]) if is_ref else row["name"], overrides_text(row, own=True),
            fmt(s["particles"][0], 6), fmt(s["coupling_steps"][0], 6), fmt(s["fe_substeps"][0], 7),
            fmt(s["stage_s"][0], 3), " (%s)" % stages if stages else "", fmt(s["run_s"][0], 3), fmt(s["cost_s"][0], 3),
            fmt(peak[0], 4, 1e-3), fmt(peak[1], 2, 1e-3),
            "-" if is_ref else pct(e.get("peak_pull_force_N")),
            "-" if is_ref else significance(e.get("peak_pull_force_N")),
            fmt(strain[0], 4, 1e6), fmt(strain[1], 2, 1e6),
            "-" if is_ref else pct(e.get("leading_end_strain_at_peak")),
            "-" if is_ref else significance(e.get("leading_end_strain_at_peak")),
            "-" if is_ref or not curve else "%.2f %%" % (100 * curve["rms_relative"]),
            "-" if is_ref or not curve else ("yes" if curve["significant"] else "no")))
    lines += [""]
    if ref["records"]:
        lines += ["The reference's own spread over its %d seed%s, as %s:" % (
            len(ref["records"]), "s" * (len(ref["records"]) != 1), kind), ""]
        for k, label, scale, unit in HEADLINE:
            if k in ref["stats"]:
                mean, spread, _ = ref["stats"][k]
                lines.append("- %s: %s ± %s%s (%s %%)" % (label, fmt(mean, 4, scale), fmt(spread, 2, scale),
                                                         " " + unit if unit else "",
                                                         fmt(100 * spread / abs(mean), 2) if mean else "-"))
        if "curve" in ref:
            lines.append("- force–displacement curve: RMS spread %.2f %% of the peak" % (
                100 * float(np.sqrt(np.mean(ref["curve"][1] ** 2))) / abs(ref["stats"]["peak_pull_force_N"][0])))
        lines += [""]
    other = [k for k in headline_keys(rows) if k not in [h for h, _, _, _ in HEADLINE[:3]]]
    if other and len(rows) > 1:
        lines += ["The other headline numbers: the reference's mean ± spread, each variant's error against it "
                  "(* significant):", "",
                  "| quantity | %s (reference) | %s |" % (ref["name"], " | ".join(row["name"] for row in rows[1:])),
                  "|---|---|" + "---|" * (len(rows) - 1)]
        for k in other:
            mean, spread, _ = ref["stats"].get(k, (float("nan"), float("nan"), 0))
            cells = []
            for row in rows[1:]:
                e = row.get("errors", {}).get(k)
                cells.append(pct(e) + ("*" if e and e.get("significant") else ""))
            lines.append("| %s | %s ± %s | %s |" % (k, fmt(mean), fmt(spread, 2), " | ".join(cells)))
        lines += [""]
    for tolerance in TOLERANCES:
        name = result["cheapest"]["%g%%" % (100 * tolerance)]
        lines.append("- Cheapest within %g %% of the reference (peak force and leading-end strain at the peak, "
                     "an error counting only when significant): **%s**%s" % (
                         100 * tolerance, name or "none",
                         "" if not name else " (cost %s s)" % fmt(next(r for r in rows if r["name"] == name)
                                                                  ["stats"]["cost_s"][0], 3)))
    lines += ["- Pareto front (peak-force error against cost, none cheaper and more accurate): %s" %
              (", ".join(result["pareto"]) or "-"), "", "![pareto](pareto.png)", "", "![curves](curves.png)", ""]
    if failed:
        lines += ["Failed runs (rerun the study to retry them):", ""]
        for r in failed:
            error = failure_of(r)
            lines.append("- %s, seed %d: `%s`%s" % (r["variant"], r["seed"], os.path.join(r["folder"], LAUNCHER_LOG),
                                                    "" if error is None else ": " + error))
        lines += [""]
    with open(os.path.join(out, "study.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")


def write_plots(out, result):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = [r for r in result["rows"] if r["records"]]
    ref = result["rows"][0]
    ref_peak = ref["stats"].get("peak_pull_force_N", (float("nan"), 0, 0))
    fig, ax = plt.subplots(figsize=(7, 4.8))
    by_name = {}
    for row in rows:
        cost = row["stats"]["cost_s"]
        if row is ref:
            error, bar = 0.0, ref_peak[1] / abs(ref_peak[0]) if ref_peak[0] else 0.0
        else:
            e = row["errors"].get("peak_pull_force_N", {})
            if e.get("relative") is None:
                continue
            error = abs(e["relative"])
            bar = (row["stats"]["peak_pull_force_N"][1] + ref_peak[1]) / abs(ref_peak[0])
        by_name[row["name"]] = (cost[0], 100 * error)
        # the bar of |error| stops at 0
        ax.errorbar([cost[0]], [100 * error], yerr=[[100 * min(bar, error)], [100 * bar]], xerr=[cost[1]],
                    fmt="s" if row is ref else "o", capsize=3, color="k" if row is ref else None)
        ax.annotate(row["name"] + (" (reference)" if row is ref else ""), (cost[0], 100 * error),
                    textcoords="offset points", xytext=(5, 5), fontsize=7)
    front = [by_name[n] for n in result["pareto"] if n in by_name]
    if len(front) > 1:
        ax.plot([p[0] for p in front], [p[1] for p in front], "k--", lw=1, label="Pareto front")
        ax.legend(fontsize=8)
    ax.set_xlabel("cost: wall time with its stages (s)")
    ax.set_ylabel("|error| of the peak pull force (%)")
    ax.set_title("error bars: spread of the variant + the reference's (peak), of the seeds' wall times", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "pareto.png"), dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4.8))
    grid = result["grid"]
    for row in rows:
        if "curve" not in row:
            continue
        mean, spread = row["curve"]
        line, = ax.plot(grid * 1e3, mean / 1e3, "k-" if row is ref else "-", lw=2 if row is ref else 1,
                        label=row["name"])
        if np.any(spread > 0):
            ax.fill_between(grid * 1e3, (mean - spread) / 1e3, (mean + spread) / 1e3, alpha=0.15,
                            color=line.get_color())
    ax.set_xlabel("leading-end displacement (mm)")
    ax.set_ylabel("pull-out force (kN)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "curves.png"), dpi=120)
    plt.close(fig)


# ------------------------------------------------------------- main

def default_fdcosim():
    """The launcher beside this script: BUILD/share/fdcosim/ -> BUILD/bin,
    or tools/ -> build/bin."""
    for candidate in (os.path.join(HERE, "..", "..", "bin", "fdcosim"), os.path.join(HERE, "..", "build", "bin", "fdcosim")):
        if os.access(candidate, os.X_OK):
            return os.path.abspath(candidate)
    return "fdcosim"


def main(argv=None):
    parser = argparse.ArgumentParser(prog="fdcosim study", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("study", help="the study file (TOML)")
    parser.add_argument("--out", help="output folder (default results/study-NAME)")
    parser.add_argument("--stage-cache", help="passed to fdcosim run: where the stages are saved and reused")
    parser.add_argument("--check", action="store_true", help="validate the study and check every run's overrides, "
                        "run nothing")
    parser.add_argument("--fdcosim", default=None, help="the fdcosim launcher (default: the one beside this script)")
    args = parser.parse_args(argv)
    args.fdcosim = os.path.abspath(args.fdcosim) if args.fdcosim else default_fdcosim()
    if args.stage_cache:
        args.stage_cache = os.path.abspath(args.stage_cache)
    try:
        study = load_study(args.study)
    except StudyError as error:
        print("fdcosim study: error: %s" % error, file=sys.stderr)
        return 2
    out = os.path.abspath(args.out or os.path.join("results", "study-" + study["name"]))
    runs = plan_runs(study, out)
    n_variants = len(study["variants"])
    print("fdcosim study %s: %s, reference %s and %d variant%s x %d seed%s = %d runs; output in %s" % (
        study["name"], study["case_file"], study["reference"]["name"], n_variants, "s" * (n_variants != 1),
        len(study["seeds"]), "s" * (len(study["seeds"]) != 1), len(runs), out), flush=True)

    failures = check_runs(args.fdcosim, study, runs)
    if failures:
        for run, lines in failures:
            sets = " ".join("--set " + a for a in run["arguments"])
            print("fdcosim study: error: %s: variant \"%s\", seed %d (%s) is not valid:" % (
                study["display"], run["variant"], run["seed"], sets), file=sys.stderr)
            for line in lines:
                print("    " + line, file=sys.stderr)
        print("fdcosim study: error: %d of %d runs have overrides the case does not take; nothing was run"
              % (len(failures), len(runs)), file=sys.stderr)
        return 1
    print("every run's overrides checked (fdcosim check)", flush=True)
    if args.check:
        return 0

    os.makedirs(out, exist_ok=True)
    runner = Study(args, study)
    signal.signal(signal.SIGINT, runner.on_signal)
    signal.signal(signal.SIGTERM, runner.on_signal)
    begin = time.monotonic()
    records, failed = runner.run_all(runs)
    if runner.interrupted:
        print("fdcosim study: interrupted; rerun the same command to resume (completed runs are kept)",
              file=sys.stderr)
        return 130
    for run in runs:
        if id(run) in records:
            records[id(run)]["_file"] = os.path.join(run["folder"], RECORD)
    records_of = {v["name"]: [records[id(r)] for r in v["runs"] if id(r) in records]
                  for v in [study["reference"]] + study["variants"]}
    result = analyse(study, records_of)
    write_json(out, study, result, failed)
    write_csv(out, result)
    write_markdown(out, study, result, failed)
    if any(row["records"] for row in result["rows"]):
        write_plots(out, result)
    print("fdcosim study %s: %d runs in %s; %s" % (study["name"], len(runs), duration(time.monotonic() - begin),
                                                  os.path.join(out, "study.md")))
    for tolerance, name in result["cheapest"].items():
        print("  cheapest within %s of %s: %s" % (tolerance, study["reference"]["name"], name or "none"))
    if failed:
        print("fdcosim study: %d run(s) failed; rerun the study to retry them" % len(failed), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
