// The ASCE (1984) axial soil force on a buried pipe, paper eq. 15: what the
// guideline predicts for the pull-out, set beside the run's peak per unit
// length (Figure 14). Its soil parameters are the paper's test soil's, not
// the DEM's grains': [fe.asce] changes them.
#pragma once

namespace fdcosim::fe {

/// The soil and interface of eq. 15, with the paper's values (Table 1,
/// section 3, the ASCE guideline's f for a smooth coating).
struct AsceInputs {
  double unit_weight = 16.0e3;        // gamma', N/m^3 (Table 1, 75 % relative density)
  double burial_depth = 0.6;          // H, m, to the pipe axis (section 3)
  double soil_friction_angle = 45.0;  // phi, degrees (Table 1)
  double interface_factor = 0.6;      // f in delta = f phi (ASCE 1984, polyethylene)
};

struct AsceAxialForce {
  double force_per_length = 0.0;  // F_A / L, N/m
  double k0 = 0.0;                // 1 - sin(phi), Jaky
  double delta_degrees = 0.0;     // f phi
};

/// Paper eq. 15 per unit length: F_A / L = gamma' H pi D (1 + K0) / 2 tan(delta).
AsceAxialForce asce_axial_force_per_length(const AsceInputs& inputs, double outside_diameter);

}  // namespace fdcosim::fe
