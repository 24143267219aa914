"""Numbers of the reference paper (FE-DE pull-out of an MDPE pipe from dense
sand, after Weerasekara 2007), in SI units, for the reports to draw beside
fdcosim's results. Each value names where it comes from.
"""
# Table 3: initial pressure around the pipe (Pa): Hoeg (1968) and the paper's
# three zones X = 0.5-1, 1.75-2.25 and 3-3.5 m (their extents and the
# locations' angles are the FE's, fe_solver/include/fdcosim/fe/pullout_summary.hpp,
# which computes the run's pressures).
LOCATIONS = ["crown", "upper_haunch", "springline", "lower_haunch", "invert"]
ZONES = ["zone1", "zone2", "zone3"]
HOEG_PA = {"crown": 5.24e3, "upper_haunch": 7.70e3, "springline": 10.16e3,
           "lower_haunch": 7.70e3, "invert": 5.24e3}
PAPER_ZONES_PA = {
    "crown": (6.22e3, 6.01e3, 5.98e3),
    "upper_haunch": (8.95e3, 7.94e3, 8.29e3),
    "springline": (11.34e3, 11.82e3, 10.78e3),
    "lower_haunch": (6.89e3, 6.63e3, 7.24e3),
    "invert": (4.87e3, 4.45e3, 4.51e3),
}
# The paper's criterion for the initial pressures: within +-15 % of Hoeg.
PRESSURE_TOLERANCE = 0.15

# Figure 8: pull-out force against leading-end displacement.
PAPER_PEAK_FORCE_N = 6.4e3          # numerical, at 14 mm
PAPER_PEAK_DISPLACEMENT_M = 0.014
MEASURED_PEAK_FORCE_N = 6.8e3       # laboratory (Weerasekara 2007)
# Figures 9-10: leading-end axial strain at the peak force, and displacement.
PAPER_PEAK_STRAIN = 3740e-6
MEASURED_PEAK_STRAIN = 3800e-6
MEASURED_PEAK_DISPLACEMENT_M = 0.012
# Figure 12: axial strain along the pipe at 14 mm leading-end displacement.
PAPER_FRONT_STRAIN_14MM = 3300e-6
PAPER_MID_STRAIN_14MM = 1000e-6
# Figure 14: peak pull-out force per unit length.
PAPER_PEAK_FORCE_PER_LENGTH = 1.68e3  # N/m
PAPER_ASCE_FORCE_PER_LENGTH = 1.13e3  # N/m, eq. 15 for the test

# Section 3: the pipe (the report's default when a run does not record it).
PIPE_OUTER_DIAMETER_M = 0.1143
# Eq. 15 (ASCE 1984) for the run's pipe is computed by the FE
# (fe_solver/include/fdcosim/fe/asce_axial_force.hpp, [fe.asce]).
