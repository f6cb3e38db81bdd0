#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace accrete::app {

// A scripted GUI session (`accrete gui MODEL --script FILE`): one command per line, `#` starts a
// comment. The commands, in the order they run:
//   set nozzle|delta-f|strategy|hollow|up|rotations|seed|epsilon VALUE
//                          change a parameter as its widget would (hollow: MM or off) and re-plan
//   wait                   until the plan is shown; prints how long it took since the last set
//   view model|voxels|field|layers|spirals|robot
//   field growing|peeling|missed
//   layer K                the layer slider; sample N: the robot's sample slider
//   needles on|off
//   clip x|y|z MM | clip off  hide what lies beyond MM along the axis
//   camera FILE.json | camera reset
//   timings off|on         hide the figures that measure the run (for reproducible pictures)
//   measure N              draw N frames and print their mean and largest time
//   screenshot FILE.png    the window, panels included
//   quit
struct ScriptCommand {
  int line = 0;
  std::string verb;
  std::vector<std::string> args;
};

// Reads and checks a script; throws core::Error naming the file and line of the first fault.
std::vector<ScriptCommand> readScript(const std::filesystem::path& path);

} // namespace accrete::app
