#pragma once

// The model options every benchmark takes: --up AXIS --scale-to MM --nozzle MM --hollow MM.

#include "accrete/core/model.h"
#include "accrete/core/voxelization.h"

#include <cstdlib>
#include <string>

namespace accrete::bench {

// Applies `key value` when it is a model option; returns whether it was one.
inline bool applyModelOption(const std::string& key, const char* value, core::LoadOptions& load,
                             core::VoxelizeOptions& voxelize) {
  if (key == "--up")
    load.up = core::parseUpAxis(value).value_or(core::UpAxis::PosZ);
  else if (key == "--scale-to")
    load.scaleTo = std::atof(value);
  else if (key == "--nozzle")
    voxelize.nozzle = std::atof(value);
  else if (key == "--hollow")
    voxelize.hollow = std::atof(value);
  else
    return false;
  return true;
}

} // namespace accrete::bench
