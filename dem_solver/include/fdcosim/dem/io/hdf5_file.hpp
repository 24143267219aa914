// The DEM's names for the shared HDF5 helper (fdcosim/common/hdf5_file.hpp):
// the states, snapshots and results of the DEM are written with it.
#pragma once

#include "fdcosim/common/hdf5_file.hpp"

namespace fdcosim::dem {

using Hdf5Error = common::Hdf5Error;
using Hdf5File = common::Hdf5File;

}  // namespace fdcosim::dem
