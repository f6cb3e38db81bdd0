#pragma once

#include "accrete/core/plan.h"

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace accrete::app {

enum class Command { Gui, Plan, Render, Verify, Help, Version };

// Everything the command line says, parsed and checked; see usage().
struct CommandLine {
  Command command = Command::Gui;
  std::optional<std::filesystem::path> input; // MODEL, or DIR for render
  core::PlanOptions plan;
  std::optional<std::filesystem::path> out;
  bool quiet = false;
  bool verify = true;              // plan: verify the written plan (--no-verify: not)
  std::optional<double> timeLimit; // plan: seconds before it stops (--time-limit)

  // verify
  std::optional<std::filesystem::path> json; // the verification as JSON

  // render
  std::string view = "model";
  std::string field = "growing"; // for view "field": growing, peeling or missed
  int32_t layer = 0;             // for views "layers", "toolpaths": the last layer shown; 0: all
  bool needles = false;          // for view "toolpaths": orientation needles on layer K
  std::optional<int64_t> sample; // for view "robot": the configuration shown (default: the last)
  bool failures = false;         // the verification's failures, in red (layers, toolpaths, robot)
  std::optional<std::filesystem::path> camera;
  Eigen::Vector2i size{1280, 800};

  // gui
  std::optional<int> frames;
  std::optional<std::filesystem::path> screenshot; // gui: save the window once the plan shows
  std::optional<std::filesystem::path> script;     // gui: a scripted session (gui/script.h)
  // render and gui: hide what lies beyond `clip` mm along axis clipAxis (0, 1, 2 = x, y, z)
  std::optional<double> clip;
  int clipAxis = 2;
};

// Throws core::Error with a one-line message on an unknown option or a bad value.
CommandLine parseCommandLine(const std::vector<std::string>& args);

std::string usage();

} // namespace accrete::app
