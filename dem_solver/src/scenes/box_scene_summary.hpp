// What the box scenes (deposition, rigid_pipe) put in their summary.json
// about the state they end in.
#pragma once

#include "fdcosim/dem/scenes/box_scene.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>

namespace fdcosim::dem {

/// Particles, porosity, the contact stress of the box (mean and vertical)
/// and the walls' stresses, and the box's height.
void summarise_box_state(nlohmann::ordered_json& summary, Simulation& simulation, BoxScene& box);

/// Writes summary.json: the keys in the order they were set, a value that is
/// not finite as null; a file that cannot be written is an error.
void write_summary(const nlohmann::ordered_json& summary, const std::filesystem::path& path);

/// Wall seconds since `start`.
double seconds_since(std::chrono::steady_clock::time_point start);

}  // namespace fdcosim::dem
