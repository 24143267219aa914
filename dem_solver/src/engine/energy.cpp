#include <fdcosim/dem/engine/energy.hpp>

namespace fdcosim::dem {

void EnergyLedger::add(const EnergyLedger& o) {
  kinetic_translational += o.kinetic_translational;
  kinetic_rotational += o.kinetic_rotational;
  elastic_normal += o.elastic_normal;
  elastic_tangential += o.elastic_tangential;
  elastic_rolling += o.elastic_rolling;
  friction_dissipated += o.friction_dissipated;
  rolling_dissipated += o.rolling_dissipated;
  damping_dissipated += o.damping_dissipated;
  gravity_work += o.gravity_work;
  boundary_work += o.boundary_work;
}

void EnergyLedger::clear_held() {
  kinetic_translational = kinetic_rotational = 0.0;
  elastic_normal = elastic_tangential = elastic_rolling = 0.0;
}

}  // namespace fdcosim::dem
