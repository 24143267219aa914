#include <fdcosim/fe/asce_axial_force.hpp>

#include <cmath>

namespace fdcosim::fe {
namespace {

constexpr double pi = 3.14159265358979323846;

double radians(double degrees) { return degrees * (pi / 180.0); }

}  // namespace

AsceAxialForce asce_axial_force_per_length(const AsceInputs& inputs, double outside_diameter) {
  AsceAxialForce out;
  out.k0 = 1.0 - std::sin(radians(inputs.soil_friction_angle));
  out.delta_degrees = inputs.interface_factor * inputs.soil_friction_angle;
  out.force_per_length = inputs.unit_weight * inputs.burial_depth * pi * outside_diameter * (1.0 + out.k0) / 2.0 *
                         std::tan(radians(out.delta_degrees));
  return out;
}

}  // namespace fdcosim::fe
