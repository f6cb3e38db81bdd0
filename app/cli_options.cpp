#include "cli_options.h"

#include "accrete/core/cell_file.h"
#include "accrete/core/errors.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

namespace accrete::app {

namespace {

using core::Error;

double parseNumber(const std::string& option, const std::string& text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value))
    throw Error(option + ": expected a number, got '" + text + "'");
  return value;
}

double parsePositive(const std::string& option, const std::string& text) {
  const double value = parseNumber(option, text);
  if (!(value > 0.0))
    throw Error(option + ": must be greater than 0, got '" + text + "'");
  return value;
}

// A number of 0 or more; `zero` says what 0 means, for the message.
double parseNonNegative(const std::string& option, const std::string& text, const char* zero) {
  const double value = parseNumber(option, text);
  if (value < 0.0)
    throw Error(option + ": must be 0 (" + zero + ") or more, got '" + text + "'");
  return value;
}

int64_t parseCount(const std::string& option, const std::string& text) {
  int64_t value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || value <= 0)
    throw Error(option + ": expected a positive whole number, got '" + text + "'");
  return value;
}

// "WxH" with positive numbers.
Eigen::Vector2d parsePair(const std::string& option, const std::string& text) {
  const size_t x = text.find('x');
  if (x == std::string::npos)
    throw Error(option + ": expected WxH, got '" + text + "'");
  return {parsePositive(option, text.substr(0, x)), parsePositive(option, text.substr(x + 1))};
}

} // namespace

std::string usage() {
  return R"(accrete - support-free multi-axis print planning (curved layers, Fermat spirals, robot poses)

Usage:
  accrete [MODEL] [options]             open the inspection GUI (the bundled model when none)
  accrete gui [MODEL] [options]         the same
  accrete plan MODEL [--out DIR] [options]
                                        plan a print and write DIR (default MODEL-NAME.accrete)
  accrete render MODEL|DIR --view VIEW --out PNG [--camera FILE.json] [--size WxH] [options]
                                        render a view headless (EGL) into a PNG
  accrete verify DIR [--json FILE]      re-check a plan folder's physical claims from its files
  accrete --help | --version

MODEL is an STL (ASCII or binary), OBJ, PLY, OFF or 3MF file in millimetres.

Model options:
  --up AXIS             file axis that becomes +z: x, y, z, -x, -y or -z (default z)
  --scale F             scale factor applied to the file (default 1)
  --scale-to MM         scale so that the longest side is MM millimetres
  --repair              mend what keeps the mesh from being a solid: duplicate vertices and
                        faces, degenerate faces, non-manifold edges, open borders, holes, shells
                        overlapping or crossing themselves (a valid solid is left as it is)
  --repair-holes N      fill holes of at most N border edges when repairing (default 64)
  --max-triangles N     refuse a mesh of more than N triangles (default 10000000)
Voxel options:
  --nozzle MM           nozzle diameter d (default 1.0)
  --voxel MM            voxel width w (default 0.8 d, §6.2.1 of Dai et al. 2018)
  --hollow MM           keep only the voxels within MM of the surface
  --max-voxels N        refuse a grid of more than N voxels (default 20000000)
  --pad-height MM       fill the gap under undersides this low down to the plate with printed
                        support (default: two layer heights; 0: none)
Decomposition options (§4 of Dai et al. 2018):
  --strategy S          auto, gcfa, sp-gcfa or pg-sp-gcfa (default auto: sp-gcfa where it
                        loses no voxel, else pg-sp-gcfa)
  --shadow S            shadow prevention: recursive or incremental (default recursive)
  --delta-f N           threshold step of the peeling-governed growth (default 1)
  --epsilon MM          Definition 3's distance to the front (default 0.625 w = d / 2)
  --peel-epsilon MM     thickness of the peeling field's sheets (default 0.5 w)
  --seed N              seed of the incremental shadow scheme's random sources (default 1)
  --support-missed      add support voxels under missed voxels and grow again
Working surface options (§4.5):
  --layer-height MM     spacing of the curved layers along the growth (default: d)
  --max-layer-height MM no point of a layer farther than this from the layers below or the
                        plate: the isovalues follow where G climbs slowest (default 1.25 x the
                        layer height; 0: one isovalue step everywhere)
  --min-layer-height MM the bound never thins a layer's thin parts below this (default 0.1 x
                        the layer height; 0: no floor)
  --no-bearing-skin     drop the layers' parts outside the model over the skin voxels that
                        hold it up (kept as support by default)
  --no-gap-fillers      leave the gaps beyond --max-layer-height that no isovalue can split
                        unbridged (partial layers bridge them by default)
  --calibration C       measured (default: the layer height over the mean gradient of G) or
                        paper (one step of G is 1.25 w, §6.2.1)
  --contour M           dual (dual contouring, default) or tetra (marching tetrahedra)
Tool-path options (§5):
  --path-width MM       distance between neighbouring passes (default: the nozzle diameter)
  --sample-spacing MM   distance between tool-path samples (default 1)
  --geodesic M          exact (CGAL shortest paths, default) or heat (the heat method)
  --nozzle-angle DEG    half-angle of the nozzle cone checked for gouging (default 30)
  --nozzle-length MM    cone length from the tip to the heater block (default 8)
Robot and machine options (§5.3):
  --rotations N         platform poses tried about the nozzle axis per sample (default 30)
  --nozzle-tip X,Y,Z    the fixed nozzle tip in the UR5's base frame, mm (default 450,0,450)
  --platform-offset MM  flange face to the platform's top (default 60)
  --cell FILE           the plate, adapter, nozzle and head from a JSON file (README); the
                        options after it override it
  --travel-clearance MM how far travels retract along the printing direction (default 5)
  --print-feed MM/S     nozzle speed along the paths (default 20)
  --travel-feed MM/S    speed of the jumps between paths (default 100)
  --extruder-output N   URScript standard digital output driving the extruder (default 0)
  --flow-control C      how robot.script lays each segment's extrusion: speed (default: the
                        extruder at one rate, the tool's speed per move) or analog (the tool
                        at the print feed, an analog output setting the extruder's rate)
  --extruder-analog-output N
                        with analog control: the standard analog output, 0 or 1 (default 0)
  --extruder-full-scale MM/S
                        with analog control: the extruder's rate at 1.0, mm of nominal bead
                        a second (default twice the print feed)
  --table AXES          5-axis G-code table: ac (tilt A, rotate C; default) or bc
  --extrusion-letter L  G-code axis letter of the extruder (default E)
Platform options:
  --platform WxD|auto   plate size in mm, centred under the model (default auto: the
                        footprint of the first layer plus a margin)
  --platform-margin MM  margin of the automatic plate (default one voxel width)
Run options:
  --out PATH            output folder (plan) or PNG file (render)
  --threads N           worker threads (default: all cores)
  --quiet               no progress (a bar on a terminal, else a line per stage)
  --time-limit S        plan: stop after S seconds, writing nothing (exit status 5)
  --no-verify           plan: do not verify the written plan (verify runs by default)
  --json FILE           verify: also write the verification as JSON
Render options:
  --view VIEW           model, voxels, field, layers, toolpaths or robot (default model)
  --field F             for the field view: growing (G), peeling (F~) or missed
  --layer K             for the layers and toolpaths views: layers 1..K, K highlighted
                        (default: all)
  --needles             for the toolpaths view: the printing orientations of layer K
  --failures            for the layers, toolpaths and robot views: where verify finds the plan
                        failing, in red (a folder's report.json verify section; a model is
                        planned and verified first)
  --sample N            for the robot view: the arm at configuration N of joints.csv, the part
                        printed up to it (default: the last)
  --clip AXIS,MM        hide what lies beyond MM along x, y or z (to look inside)
  --camera FILE.json    camera to render from (as the GUI saves it); default: a fitted 3/4 view
  --size WxH            image size in pixels (default 1280x800)
GUI options:
  --frames N            quit after N frames
  --screenshot PNG      once the plan is shown, save the window (panels included) and quit
  --script FILE         run a scripted session: set parameters, wait for the plan, set views,
                        save screenshots, measure frames (see the README)

Exit status: 0 success, 2 bad input or options, 3 no display or EGL device, 4 a plan that
verify finds breaking a check (the plan is written in full), 130 cancelled.
)";
}

CommandLine parseCommandLine(const std::vector<std::string>& args) {
  CommandLine cl;
  size_t first = 0;
  if (!args.empty()) {
    const std::string& a = args[0];
    if (a == "plan")
      cl.command = Command::Plan, first = 1;
    else if (a == "render")
      cl.command = Command::Render, first = 1;
    else if (a == "gui")
      cl.command = Command::Gui, first = 1;
    else if (a == "verify")
      cl.command = Command::Verify, first = 1;
  }

  bool viewGiven = false;
  using Handler = std::function<void(const std::string& option, const std::string& value)>;
  const std::map<std::string, Handler> valued = {
      {"--up",
       [&](const std::string& o, const std::string& v) {
         const auto axis = core::parseUpAxis(v);
         if (!axis)
           throw Error(o + ": expected x, y, z, -x, -y or -z, got '" + v + "'");
         cl.plan.load.up = *axis;
       }},
      {"--scale", [&](const std::string& o,
                      const std::string& v) { cl.plan.load.scale = parsePositive(o, v); }},
      {"--scale-to", [&](const std::string& o,
                         const std::string& v) { cl.plan.load.scaleTo = parsePositive(o, v); }},
      {"--max-triangles",
       [&](const std::string& o, const std::string& v) {
         cl.plan.load.maxTriangles = parseCount(o, v);
       }},
      {"--repair-holes",
       [&](const std::string& o, const std::string& v) {
         cl.plan.load.repairOptions.maxHoleEdges = int(std::min<int64_t>(parseCount(o, v), 1 << 30));
       }},
      {"--nozzle", [&](const std::string& o,
                       const std::string& v) { cl.plan.voxelize.nozzle = parsePositive(o, v); }},
      {"--voxel", [&](const std::string& o,
                      const std::string& v) { cl.plan.voxelize.voxelWidth = parsePositive(o, v); }},
      {"--hollow", [&](const std::string& o,
                       const std::string& v) { cl.plan.voxelize.hollow = parsePositive(o, v); }},
      {"--pad-height",
       [&](const std::string& o, const std::string& v) {
         cl.plan.voxelize.padHeight = parseNonNegative(o, v, "no pads");
       }},
      {"--max-voxels",
       [&](const std::string& o, const std::string& v) {
         cl.plan.voxelize.maxVoxels = parseCount(o, v);
       }},
      {"--platform",
       [&](const std::string& o, const std::string& v) {
         if (v == "auto")
           cl.plan.platform.size.reset();
         else
           cl.plan.platform.size = parsePair(o, v);
       }},
      {"--platform-margin",
       [&](const std::string& o, const std::string& v) {
         const double m = parseNumber(o, v);
         if (m < 0.0)
           throw Error(o + ": must not be negative, got '" + v + "'");
         cl.plan.platform.margin = m;
       }},
      {"--threads",
       [&](const std::string& o, const std::string& v) {
         cl.plan.threads = int(std::min<int64_t>(parseCount(o, v), 1024));
       }},
      {"--out", [&](const std::string&, const std::string& v) { cl.out = v; }},
      {"--time-limit",
       [&](const std::string& o, const std::string& v) { cl.timeLimit = parsePositive(o, v); }},
      {"--strategy",
       [&](const std::string& o, const std::string& v) {
         const auto s = core::parseGrowStrategy(v);
         if (!s)
           throw Error(o + ": expected auto, gcfa, sp-gcfa or pg-sp-gcfa, got '" + v + "'");
         cl.plan.decompose.grow.strategy = *s;
       }},
      {"--shadow",
       [&](const std::string& o, const std::string& v) {
         const auto s = core::parseShadowScheme(v);
         if (!s)
           throw Error(o + ": expected recursive or incremental, got '" + v + "'");
         cl.plan.decompose.grow.shadow = *s;
       }},
      {"--delta-f",
       [&](const std::string& o, const std::string& v) {
         cl.plan.decompose.grow.deltaF = int32_t(std::min<int64_t>(parseCount(o, v), 1 << 20));
       }},
      {"--epsilon",
       [&](const std::string& o, const std::string& v) {
         const double e = parseNumber(o, v);
         if (e < 0.0)
           throw Error(o + ": must not be negative, got '" + v + "'");
         cl.plan.decompose.grow.epsilon = e;
       }},
      {"--peel-epsilon",
       [&](const std::string& o, const std::string& v) {
         const double e = parseNumber(o, v);
         if (e < 0.0)
           throw Error(o + ": must not be negative, got '" + v + "'");
         cl.plan.decompose.peel.epsilon = e;
       }},
      {"--seed",
       [&](const std::string& o, const std::string& v) {
         uint64_t seed = 0;
         const char* end = v.data() + v.size();
         auto [ptr, ec] = std::from_chars(v.data(), end, seed);
         if (ec != std::errc() || ptr != end)
           throw Error(o + ": expected a whole number, got '" + v + "'");
         cl.plan.decompose.grow.seed = seed;
       }},
      {"--layer",
       [&](const std::string& o, const std::string& v) {
         cl.layer = int32_t(std::min<int64_t>(parseCount(o, v), 1 << 30));
       }},
      {"--layer-height",
       [&](const std::string& o, const std::string& v) {
         cl.plan.surfaces.layerHeight = parsePositive(o, v);
       }},
      {"--max-layer-height",
       [&](const std::string& o, const std::string& v) {
         cl.plan.surfaces.maxLayerHeight = parseNonNegative(o, v, "no bound");
       }},
      {"--min-layer-height",
       [&](const std::string& o, const std::string& v) {
         cl.plan.surfaces.minLayerHeight = parseNonNegative(o, v, "no floor");
       }},
      {"--calibration",
       [&](const std::string& o, const std::string& v) {
         const auto c = core::parseLayerCalibration(v);
         if (!c)
           throw Error(o + ": expected measured or paper, got '" + v + "'");
         cl.plan.surfaces.calibration = *c;
       }},
      {"--path-width",
       [&](const std::string& o, const std::string& v) {
         cl.plan.toolpaths.pathWidth = parsePositive(o, v);
       }},
      {"--sample-spacing",
       [&](const std::string& o, const std::string& v) {
         cl.plan.toolpaths.sampleSpacing = parsePositive(o, v);
       }},
      {"--geodesic",
       [&](const std::string& o, const std::string& v) {
         const auto g = core::parseGeodesicMethod(v);
         if (!g)
           throw Error(o + ": expected exact or heat, got '" + v + "'");
         cl.plan.toolpaths.geodesic = *g;
       }},
      {"--nozzle-angle",
       [&](const std::string& o, const std::string& v) {
         const double a = parsePositive(o, v);
         if (a >= 90.0)
           throw Error(o + ": must be below 90 degrees, got '" + v + "'");
         cl.plan.toolpaths.nozzle.coneHalfAngleDeg = a;
       }},
      {"--nozzle-length",
       [&](const std::string& o, const std::string& v) {
         cl.plan.toolpaths.nozzle.coneLength = parsePositive(o, v);
       }},
      {"--rotations",
       [&](const std::string& o, const std::string& v) {
         const int64_t n = parseCount(o, v);
         if (n > 255)
           throw Error(o + ": at most 255, got '" + v + "'");
         cl.plan.robot.rotations = int(n);
       }},
      {"--nozzle-tip",
       [&](const std::string& o, const std::string& v) {
         double x[3];
         char tail = 0;
         if (std::sscanf(v.c_str(), "%lf,%lf,%lf%c", &x[0], &x[1], &x[2], &tail) != 3 ||
             !std::isfinite(x[0] + x[1] + x[2]))
           throw Error(o + ": expected X,Y,Z in mm, got '" + v + "'");
         cl.plan.robot.cell.nozzleTip = Eigen::Vector3d(x[0], x[1], x[2]);
       }},
      {"--cell",
       [&](const std::string&, const std::string& v) { core::applyCellFile(v, cl.plan); }},
      {"--travel-clearance",
       [&](const std::string& o, const std::string& v) {
         cl.plan.robot.travelClearance = parsePositive(o, v);
         cl.plan.gcode.clearance = cl.plan.robot.travelClearance;
       }},
      {"--platform-offset",
       [&](const std::string& o, const std::string& v) {
         cl.plan.robot.cell.adapter.offset = parsePositive(o, v);
       }},
      {"--print-feed",
       [&](const std::string& o, const std::string& v) {
         cl.plan.robot.printFeed = parsePositive(o, v);
         cl.plan.gcode.printFeed = 60.0 * cl.plan.robot.printFeed;
       }},
      {"--travel-feed",
       [&](const std::string& o, const std::string& v) {
         cl.plan.robot.travelFeed = parsePositive(o, v);
         cl.plan.gcode.travelFeed = 60.0 * cl.plan.robot.travelFeed;
       }},
      {"--extruder-output",
       [&](const std::string& o, const std::string& v) {
         const int64_t n = v == "0" ? 0 : parseCount(o, v);
         if (n > 7)
           throw Error(o + ": the standard digital outputs are 0..7, got '" + v + "'");
         cl.plan.robot.extrusionOutput = int(n);
       }},
      {"--flow-control",
       [&](const std::string& o, const std::string& v) {
         const auto c = core::parseFlowControl(v);
         if (!c)
           throw Error(o + ": expected speed or analog, got '" + v + "'");
         cl.plan.robot.flowControl = *c;
       }},
      {"--extruder-analog-output",
       [&](const std::string& o, const std::string& v) {
         if (v != "0" && v != "1")
           throw Error(o + ": the standard analog outputs are 0 and 1, got '" + v + "'");
         cl.plan.robot.extruderAnalogOutput = v == "1" ? 1 : 0;
       }},
      {"--extruder-full-scale",
       [&](const std::string& o, const std::string& v) {
         cl.plan.robot.analogFullScale = parsePositive(o, v);
       }},
      {"--table",
       [&](const std::string& o, const std::string& v) {
         if (v != "ac" && v != "bc")
           throw Error(o + ": expected ac or bc, got '" + v + "'");
         cl.plan.gcode.kinematics.axes = v == "ac" ? core::TableAxes::AC : core::TableAxes::BC;
       }},
      {"--extrusion-letter",
       [&](const std::string& o, const std::string& v) {
         const std::string taken = "XYZABCFGMNST";
         if (v.size() != 1 || !std::isupper(static_cast<unsigned char>(v[0])) ||
             taken.find(v[0]) != std::string::npos)
           throw Error(o + ": expected one capital letter not used by the program, got '" + v +
                       "'");
         cl.plan.gcode.extrusionLetter = v[0];
       }},
      {"--sample",
       [&](const std::string& o, const std::string& v) {
         cl.sample = v == "0" ? 0 : parseCount(o, v);
       }},
      {"--contour",
       [&](const std::string& o, const std::string& v) {
         const auto m = core::parseContourMethod(v);
         if (!m)
           throw Error(o + ": expected dual or tetra, got '" + v + "'");
         cl.plan.surfaces.method = *m;
       }},
      {"--field",
       [&](const std::string& o, const std::string& v) {
         if (v != "growing" && v != "peeling" && v != "missed")
           throw Error(o + ": expected growing, peeling or missed, got '" + v + "'");
         cl.field = v;
       }},
      {"--view",
       [&](const std::string& o, const std::string& v) {
         if (v != "model" && v != "voxels" && v != "field" && v != "layers" && v != "toolpaths" &&
             v != "robot")
           throw Error(o + ": expected model, voxels, field, layers, toolpaths or robot, got '" +
                       v + "'");
         cl.view = v;
         viewGiven = true;
       }},
      {"--camera", [&](const std::string&, const std::string& v) { cl.camera = v; }},
      {"--json", [&](const std::string&, const std::string& v) { cl.json = v; }},
      {"--size",
       [&](const std::string& o, const std::string& v) {
         const Eigen::Vector2d s = parsePair(o, v);
         if (s.x() != std::floor(s.x()) || s.y() != std::floor(s.y()) || s.maxCoeff() > 16384)
           throw Error(o + ": expected whole pixel sizes up to 16384, got '" + v + "'");
         cl.size = s.cast<int>();
       }},
      {"--screenshot", [&](const std::string&, const std::string& v) { cl.screenshot = v; }},
      {"--script", [&](const std::string&, const std::string& v) { cl.script = v; }},
      {"--clip",
       [&](const std::string& o, const std::string& v) {
         const size_t comma = v.find(',');
         const std::string axis = v.substr(0, comma);
         if (comma == std::string::npos || (axis != "x" && axis != "y" && axis != "z"))
           throw Error(o + ": expected x, y or z and a distance, as z,12.5, got '" + v + "'");
         cl.clipAxis = axis[0] - 'x';
         cl.clip = parseNumber(o, v.substr(comma + 1));
       }},
      {"--frames",
       [&](const std::string& o, const std::string& v) { cl.frames = int(parseCount(o, v)); }},
  };

  bool scaleGiven = false;
  std::vector<std::string> positional;
  for (size_t i = first; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h") {
      cl.command = Command::Help;
      return cl;
    }
    if (arg == "--version") {
      cl.command = Command::Version;
      return cl;
    }
    if (arg == "--quiet" || arg == "-q") {
      cl.quiet = true;
      continue;
    }
    if (arg == "--repair") {
      cl.plan.load.repair = true;
      continue;
    }
    if (arg == "--no-verify") {
      cl.verify = false;
      continue;
    }
    if (arg == "--needles") {
      cl.needles = true;
      continue;
    }
    if (arg == "--failures") {
      cl.failures = true;
      continue;
    }
    if (arg == "--support-missed") {
      cl.plan.decompose.supportMissed = true;
      continue;
    }
    if (arg == "--no-bearing-skin") {
      cl.plan.surfaces.bearingSkin = false;
      continue;
    }
    if (arg == "--no-gap-fillers") {
      cl.plan.surfaces.gapFillers = false;
      continue;
    }
    if (arg.size() > 1 && arg[0] == '-' && arg != "-") {
      std::string name = arg, value;
      bool inline_ = false;
      if (const size_t eq = arg.find('='); eq != std::string::npos && arg.rfind("--", 0) == 0) {
        name = arg.substr(0, eq);
        value = arg.substr(eq + 1);
        inline_ = true;
      }
      const auto handler = valued.find(name);
      if (handler == valued.end())
        throw Error("unknown option " + name + " (see accrete --help)");
      if (!inline_) {
        if (i + 1 >= args.size())
          throw Error(name + ": missing value");
        value = args[++i];
      }
      scaleGiven |= name == "--scale";
      handler->second(name, value);
      continue;
    }
    positional.push_back(arg);
  }
  if (scaleGiven && cl.plan.load.scaleTo)
    throw Error("--scale and --scale-to cannot be combined");
  if (positional.size() > 1)
    throw Error("unexpected argument '" + positional[1] + "' (see accrete --help)");
  if (!positional.empty())
    cl.input = positional[0];

  switch (cl.command) {
  case Command::Plan:
    if (!cl.input)
      throw Error("plan: missing MODEL (see accrete --help)");
    break;
  case Command::Verify:
    if (!cl.input)
      throw Error("verify: missing DIR (see accrete --help)");
    break;
  case Command::Render:
    if (!cl.input)
      throw Error("render: missing MODEL or DIR (see accrete --help)");
    if (!cl.out)
      throw Error("render: missing --out PNG");
    if (!viewGiven)
      cl.view = "model";
    break;
  default:
    break;
  }
  return cl;
}

} // namespace accrete::app
