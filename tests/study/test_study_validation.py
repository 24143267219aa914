#!/usr/bin/env python3
"""`fdcosim study` refuses a bad study before anything runs (README
"Studies": the study file is validated like a case, and every run's
overrides are checked with `fdcosim check CASE --set ...` first):

1. a variant with a misspelt override (`fe.pull.sped`) is named, with its
   --set and the case reader's reason, and nothing runs: no output folder,
   no stage cache, no run started;
2. an unknown key of the study file is named with its value and the keys
   expected there (exit 2), nothing checked or run;
3. `--check` of a good study checks every run and runs none.

No tolerance: these are messages and folders, checked exactly.

usage: test_study_validation.py BIN_DIR CASE_TOML WORK_DIR
"""
import os
import shutil
import subprocess
import sys

failures = []


def check(condition, message):
    print(("ok   " if condition else "FAIL ") + message)
    if not condition:
        failures.append(message)


def study(bin_dir, work, text, *extra):
    path = os.path.join(work, "study.toml")
    with open(path, "w") as fh:
        fh.write(text)
    command = [os.path.join(bin_dir, "fdcosim"), "study", path, "--out", os.path.join(work, "out"),
               "--stage-cache", os.path.join(work, "cache"), *extra]
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
    print(result.stdout + result.stderr)
    return result


def main():
    bin_dir, case, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    head = '[study]\nname = "bad"\ncase = "%s"\nseeds = [1, 2]\n' % os.path.abspath(case)
    nothing = lambda: not os.path.exists(os.path.join(work, "out")) and not os.path.exists(os.path.join(work, "cache"))  # noqa: E731

    # 1. the misspelt override of one variant
    r = study(bin_dir, work, head + '[[variants]]\nname = "parallel"\nset = { "coupling.scheme" = "parallel", "coupling.accept_lag_error" = true }\n'
              '[[variants]]\nname = "typo"\nset = { "fe.pull.sped" = 0.01 }\n')
    check(r.returncode == 1, "a bad override: exit 1 (got %d)" % r.returncode)
    check('variant "typo", seed 1' in r.stderr and "--set fe.pull.sped=0.01" in r.stderr,
          "the variant and its --set are named")
    check("unknown key fe.pull.sped = 0.01" in r.stderr, "with the case reader's reason")
    check('variant "parallel"' not in r.stderr, "the good variant is not blamed")
    check("nothing was run" in r.stderr and "running" not in r.stdout, "it says nothing was run")
    check(nothing(), "no output folder and no stage cache were made")

    # 2. an unknown key of the study file
    r = study(bin_dir, work, head.replace("seeds", "sedes") + '[[variants]]\nname = "v"\n')
    check(r.returncode == 2, "an unknown study key: exit 2 (got %d)" % r.returncode)
    check("unknown key study.sedes = [1, 2]: not a key of [study] (expected one of: name, case, description, "
          "seeds, set)" in r.stderr, "the key is named with its value and the keys expected")
    check("checked" not in r.stdout and nothing(), "nothing was checked or made")

    # 3. --check of a good study
    r = study(bin_dir, work, head + '[[variants]]\nname = "parallel"\nset = { "coupling.scheme" = "parallel", "coupling.accept_lag_error" = true }\n',
              "--check")
    check(r.returncode == 0, "--check of a good study: exit 0 (got %d)" % r.returncode)
    check("4 runs" in r.stdout and "every run's overrides checked" in r.stdout, "the 4 runs are checked")
    check(nothing(), "--check runs nothing")

    print("%d failure(s)" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
