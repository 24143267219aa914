// What the box scenes (deposition, rigid_pipe) put in their summary.json
// about the state they end in.
#pragma once

#include "fdcosim/dem/scenes/box_scene.hpp"

#include <nlohmann/json.hpp>

#include <chrono>

namespace fdcosim::dem {

/// Particles, porosity, the contact stress of the box (mean and vertical)
/// and the walls' stresses, and the box's height.
void summarise_box_state(nlohmann::json& summary, Simulation& simulation, BoxScene& box);

/// Wall seconds since `start`.
double seconds_since(std::chrono::steady_clock::time_point start);

}  // namespace fdcosim::dem
