// The declared format version of each stage fdcosim-dem makes, answered by
// `fdcosim-dem --stage-version NAME`. The launcher keys a saved stage on its
// input case sections and this number (coupler/src/stage_pipeline.cpp), not on
// this program's bytes, so a rebuild that leaves the stage alone reuses it.
#pragma once

namespace fdcosim::dem::app {

/// Stage "packing" (generate the grains around the pipe's stand-in, compact,
/// settle under the surcharge; DIR/packing.h5, case_mode.cpp).
/// Bump this when the packing's algorithm or file format changes.
constexpr int packing_stage_version = 1;

}  // namespace fdcosim::dem::app
