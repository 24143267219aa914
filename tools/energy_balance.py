#!/usr/bin/env python3
"""The coupled energy balance of a pull-out run (docs/stability.md).

usage: tools/energy_balance.py RESULTS_DIR      # prints the balance as JSON

The work put in, by the pull's actuator, gravity on the grains and the box's
walls (the servo top wall), equals what the pipe and the soil hold and what
they dissipated:

    W_pull + W_gravity + W_walls
        = [K + U + D_damping]_pipe + [K + E - E_0 + D_friction + D_rolling + D_damping]_soil + R

The pipe's side is the FE's ledger (fe.h5, explicit_solver.hpp: the work of
the actuators and of the loads P, the damping's loss), the soil's the DEM's
(dem_energy.csv, energy.hpp). The soil's forces do work on the pipe in the
FE and the pipe's motion does work on the grains in the DEM; the two cancel
but for the coupling's own error, so the residual R is the sum of three
checkable parts: the FE's own balance, the DEM's own balance and that
interface mismatch. Each closes to the time discretisation in a serial run
(the tiny end-to-end case: 0.04 % of the pull's work); a lagged coupling
scheme shows up in the mismatch.
"""
import csv
import json
import os
import sys

TOLERANCE = 0.01  # of the energy in play: tests/end_to_end/test_pullout_end_to_end.py, docs/stability.md


def _fe_ledger(results):
    import h5py
    path = os.path.join(results, "fe.h5")
    if not os.path.isfile(path):
        return None
    with h5py.File(path, "r") as h5:
        s = h5["series"]
        if "actuator_work" not in s:
            return None
        last = {k: float(s[k][-1]) for k in ("time", "actuator_work", "load_work", "damping_loss",
                                              "kinetic_energy", "internal_energy")}
        last["initial"] = float(h5["run"].attrs.get("initial_energy", 0.0)) if "run" in h5 else 0.0
    return last


def _dem_ledger(results):
    path = os.path.join(results, "dem_energy.csv")
    if not os.path.isfile(path):
        return None
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        return None
    last = {k: float(v) for k, v in rows[-1].items()}
    # energy.hpp: balance_error = kinetic + elastic + dissipated - initial - work
    dissipated = last["friction_dissipated"] + last["rolling_dissipated"] + last["damping_dissipated"]
    last["initial"] = (last["kinetic"] + last["elastic"] + dissipated - last["gravity_work"] - last["boundary_work"]
                       - last["balance_error"])
    return last


def coupled_energy_balance(results):
    """The balance at the run's end (J), or None if either ledger is missing."""
    fe, dem = _fe_ledger(results), _dem_ledger(results)
    if fe is None or dem is None:
        return None
    walls = dem["boundary_work"] - dem["interface_work"]
    work_in = {"pull": fe["actuator_work"], "gravity": dem["gravity_work"], "walls": walls}
    pipe = {"kinetic": fe["kinetic_energy"], "strain": fe["internal_energy"] - fe["initial"],
            "damping": fe["damping_loss"]}
    # The soil held kinetic and elastic energy at the run's start (the packing
    # under its surcharge): its change is what counts.
    soil = {"stored_change": dem["kinetic"] + dem["elastic"] - dem["initial"], "kinetic": dem["kinetic"],
            "friction": dem["friction_dissipated"], "rolling": dem["rolling_dissipated"],
            "damping": dem["damping_dissipated"]}
    fe_residual = (fe["kinetic_energy"] + fe["internal_energy"] + fe["damping_loss"] - fe["initial"]
                   - fe["actuator_work"] - fe["load_work"])
    mismatch = fe["load_work"] + dem["interface_work"]
    residual = fe_residual + dem["balance_error"] + mismatch
    # The energy in play: the work put in and what the pipe and the soil held
    # at the start (a settled bed under its surcharge holds more than a hold
    # without a pull puts in).
    scale = sum(abs(w) for w in work_in.values()) + fe["initial"] + dem["initial"]
    return {
        "time_s": fe["time"],
        "work_in_J": work_in,
        "pipe_J": pipe,
        "soil_J": soil,
        "soil_on_pipe_work_J": fe["load_work"],
        "pipe_on_soil_work_J": dem["interface_work"],
        "fe_residual_J": fe_residual,
        "dem_residual_J": dem["balance_error"],
        "interface_mismatch_J": mismatch,
        "residual_J": residual,
        "energy_in_play_J": scale,
        "relative_residual": residual / scale if scale > 0.0 else float("nan"),
        "tolerance": TOLERANCE,
    }


def balance_line(balance):
    """One paragraph of report.md."""
    w, p, s = balance["work_in_J"], balance["pipe_J"], balance["soil_J"]
    ok = abs(balance["relative_residual"]) <= balance["tolerance"]
    return ("Energy balance at t = %.3f s (tools/energy_balance.py): the pull put in %.3g J, gravity %.3g J and the "
            "walls %.3g J; the pipe holds %.3g J of strain and %.2g J of kinetic energy and its damping took %.3g J; "
            "the soil's contacts dissipated %.3g J by friction and %.3g J by rolling, its damping %.3g J, and its "
            "stored energy changed by %.3g J. Residual %.2g J, %.2g %% of the energy in play (the work put in and "
            "the energy held at the start; FE %.2g J, DEM %.2g J, "
            "interface %.2g J): %s." % (
                balance["time_s"], w["pull"], w["gravity"], w["walls"], p["strain"], p["kinetic"], p["damping"],
                s["friction"], s["rolling"], s["damping"], s["stored_change"], balance["residual_J"],
                100.0 * balance["relative_residual"], balance["fe_residual_J"], balance["dem_residual_J"],
                balance["interface_mismatch_J"],
                "closed" if ok else "**beyond the %.0f %% tolerance: energy is created or lost somewhere**"
                % (100.0 * balance["tolerance"])))


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    balance = coupled_energy_balance(sys.argv[1])
    if balance is None:
        sys.exit("energy_balance: %s has no fe.h5 with the work columns or no dem_energy.csv" % sys.argv[1])
    print(json.dumps(balance, indent=2))


if __name__ == "__main__":
    main()
