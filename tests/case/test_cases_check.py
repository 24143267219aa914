#!/usr/bin/env python3
"""Every case folder of cases/ passes `fdcosim check` (the launcher's
sections, then `fdcosim-fe --check` and `fdcosim-dem --check` on theirs), and
so do the variants their READMEs tell users to run: the 0.5 m slice of the
whole chamber (cases/pullout_chamber/README.md, "A slice of the chamber").
A case whose [dem] ranks is above 1 needs its MPI launcher on PATH to pass:
the chamber's 64 ranks are checked on this machine's mpirun, and without one
the check must say so, naming dem.mpiexec.

usage: test_cases_check.py BIN_DIR CASES_DIR
"""
import os
import shutil
import subprocess
import sys

# The overrides of the chamber's README that make the 0.5 m slice: the box
# 0.5 m long, the pipe 5 cm longer (it stands out of the front wall as in the
# whole case) in 11 elements of 5 cm, the stand-in likewise, 2 DEM ranks.
CHAMBER_SLICE = ["--set", "dem.box.size=[0.5, 2.5, 1.3]", "--set", "fe.pipe.length=0.55",
                 "--set", "fe.pipe.elements_along=11", "--set", "dem.pipe.n_along=11", "--set", "dem.ranks=2"]

failures = []


def check(condition, message, output=""):
    print(("ok   " if condition else "FAIL ") + message)
    if not condition:
        print(output[-3000:])
        failures.append(message)


def fdcosim_check(bin_dir, case, *extra, env=None):
    result = subprocess.run([os.path.join(bin_dir, "fdcosim"), "check", case, *extra], capture_output=True, text=True,
                            env=env)
    return result.returncode, result.stdout + result.stderr


def main():
    bin_dir, cases_dir = sys.argv[1:3]
    folders = sorted(name for name in os.listdir(cases_dir) if os.path.isfile(os.path.join(cases_dir, name, "case.toml")))
    check("pullout_chamber" in folders, "cases/pullout_chamber is a case folder")
    has_mpirun = shutil.which("mpirun") is not None
    for name in folders:
        case = os.path.join(cases_dir, name)
        if name == "pullout_chamber" and not has_mpirun:
            print("skip %s: no mpirun on PATH for its 64 ranks (checked without one below)" % name)
            continue
        status, output = fdcosim_check(bin_dir, case)
        check(status == 0, "fdcosim check cases/%s" % name, output)
    chamber = os.path.join(cases_dir, "pullout_chamber")
    if has_mpirun:
        status, output = fdcosim_check(bin_dir, chamber, *CHAMBER_SLICE)
        check(status == 0, "fdcosim check cases/pullout_chamber with the slice's overrides", output)
    # Without its MPI launcher the chamber is refused, naming the key and the value.
    status, output = fdcosim_check(bin_dir, chamber, "--set", "dem.mpiexec=no-such-mpiexec")
    check(status != 0 and 'dem.mpiexec = "no-such-mpiexec": not found on PATH' in output,
          "the chamber without its MPI launcher is refused naming dem.mpiexec", output)
    if failures:
        sys.exit("%d failure(s)" % len(failures))


if __name__ == "__main__":
    main()
