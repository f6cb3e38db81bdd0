#pragma once

#include "accrete/core/plan.h"

#include <filesystem>
#include <string>

namespace accrete::core {

// A cell described in a JSON file: the plate, the adapter that carries it, the nozzle's place and
// the head. Every key is optional; what is given replaces the option, what is not keeps it:
//
//   {
//     "plate":   {"size_mm": [80, 60] | "auto", "margin_mm": 0.8, "thickness_mm": 2},
//     "adapter": {"offset_mm": 60, "radius_mm": 31.5},
//     "nozzle":  {"tip_mm": [450, 0, 450], "axis": [0, 0, -1], "cone_half_angle_deg": 30,
//                 "cone_length_mm": 8, "clearance_mm": 1},
//     "head":    {"heater_block_mm": [20, 12], "carriage_length_mm": 100},
//     "robot":   {"table_z_mm": 0, "clearance_mm": 5}
//   }
//
// Throws Error naming the file and the key at fault (an unknown key too, so that a misspelt one
// is not silently ignored).
void applyCellFile(const std::filesystem::path& file, PlanOptions& options);
void applyCellJson(const std::string& text, const std::string& name, PlanOptions& options);

} // namespace accrete::core
