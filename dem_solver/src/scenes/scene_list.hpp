// The scenes the registry lists (scene_registry.cpp), one file each.
#pragma once

#include "fdcosim/dem/scenes/scene.hpp"

namespace fdcosim::dem::scene_list {

const Scene& deposition();  // deposition_scene.cpp
const Scene& rigid_pipe();  // rigid_pipe_scene.cpp
const Scene& pullout();     // pullout_scene.cpp
const Scene& triaxial();    // triaxial_case.cpp

}  // namespace fdcosim::dem::scene_list
