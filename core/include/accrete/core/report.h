#pragma once

#include "accrete/core/plan.h"

#include <nlohmann/json.hpp>

namespace accrete::core {

// The options of a run, every one resolved (defaults filled in), as report.json stores them.
nlohmann::ordered_json optionsToJson(const PlanOptions& options);

// report.json: model, options, results of each stage, timings and peak memory.
// Later stages add their own keys; numbers are JSON numbers.
nlohmann::ordered_json makeReport(const Plan& plan);

// report.json's "gcode" section: the table's kinematics and the program's statistics.
nlohmann::ordered_json gcodeReport(const GcodeStats& stats, const GcodeOptions& options);

// JSON text indented by two spaces, with arrays of numbers kept on one line so that points and
// matrices stay readable; ends with a newline.
std::string formatJson(const nlohmann::ordered_json& json);

} // namespace accrete::core
