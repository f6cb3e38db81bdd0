#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace accrete::app {

// A scripted GUI session (`accrete gui MODEL --script FILE`): one command per line, `#` starts a
// comment. The commands, in the order they run:
//   open MODEL [MORE...]   open a model as if the files were dropped on the window: the first
//                          is planned from scratch, the rest are ignored (and said to be)
//   set nozzle|delta-f|strategy|hollow|up|rotations|seed|epsilon|scale|repair VALUE
//                          change a parameter as its widget would (hollow: MM or off; scale: the
//                          longest side in MM or off; repair: on or off) and re-plan
//   wait                   until the plan and its verification are shown; prints how long it
//                          took since the last set and which checks fail
//   wait drop              until files are dropped on the window and their run has ended;
//                          prints what was opened or why it failed, and goes on either way
//   view model|voxels|field|layers|spirals|robot
//   field growing|peeling|missed
//   layer K                the layer slider; sample N: the robot's sample slider
//   needles on|off
//   failures on|off        the verification's failures drawn in red (the Show failures box)
//   failure next|previous  as the Next / Previous buttons: the camera, the layer and the sample
//                          sliders to the next failure of the failing checks; prints its check,
//                          sample, layer and what fails there; needs a verified plan, so it
//                          follows a wait
//   clip x|y|z MM | clip off  hide what lies beyond MM along the axis
//   camera FILE.json | camera reset
//   timings off|on         hide the figures that measure the run (for reproducible pictures)
//   measure N [full]       draw N frames and print their mean and largest time: the camera
//                          orbiting a degree a frame, as a drag turns it (the view drawn at
//                          one sample), or with full the view drawn at full quality every frame
//   screenshot FILE.png    the window, panels included
//   export DIR             write the plan's outputs (as `accrete plan --out DIR`); needs a
//                          complete plan, so it normally follows a wait
//   quit
struct ScriptCommand {
  int line = 0;
  std::string verb;
  std::vector<std::string> args;
};

// Paths are relative to the working folder. Reads and checks a script (the models to open must
// exist, the export folders must be writable as `accrete plan --out` would take them); throws
// core::Error naming the file and line of the first fault.
std::vector<ScriptCommand> readScript(const std::filesystem::path& path);

} // namespace accrete::app
