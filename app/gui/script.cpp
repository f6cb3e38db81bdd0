#include "script.h"

#include "accrete/core/errors.h"
#include "accrete/core/mesh_io.h"
#include "accrete/core/output_folder.h"

#include <cstdint>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace accrete::app {

namespace {

bool isNumber(const std::string& s) {
  std::istringstream in(s);
  double x = 0.0;
  char tail = 0;
  return static_cast<bool>(in >> x) && !(in >> tail);
}

} // namespace

std::vector<ScriptCommand> readScript(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in)
    throw core::Error("cannot open", path.string());
  // Verb -> (fewest, most arguments).
  static const std::map<std::string, std::pair<size_t, size_t>> arity = {
      {"set", {2, 2}},    {"wait", {0, 1}},        {"view", {1, 1}},    {"field", {1, 1}},
      {"layer", {1, 1}},  {"sample", {1, 1}},      {"needles", {1, 1}}, {"clip", {1, 2}},
      {"camera", {1, 1}}, {"timings", {1, 1}},     {"measure", {1, 2}}, {"screenshot", {1, 1}},
      {"quit", {0, 0}},   {"open", {1, SIZE_MAX}}, {"export", {1, 1}},  {"failures", {1, 1}},
      {"failure", {1, 1}}};
  static const std::set<std::string> parameters = {"nozzle", "delta-f",   "strategy", "hollow",
                                                   "up",     "rotations", "seed",     "epsilon",
                                                   "scale",  "repair"};
  static const std::set<std::string> views = {"model",  "voxels",  "field",
                                              "layers", "spirals", "robot"};
  std::vector<ScriptCommand> out;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (const size_t hash = text.find('#'); hash != std::string::npos)
      text.erase(hash);
    std::istringstream words(text);
    ScriptCommand c;
    c.line = line;
    if (!(words >> c.verb))
      continue;
    for (std::string w; words >> w;)
      c.args.push_back(w);
    auto fail = [&](const std::string& why) {
      throw core::Error("line " + std::to_string(line) + ": " + why, path.string());
    };
    const auto a = arity.find(c.verb);
    if (a == arity.end())
      fail("unknown command '" + c.verb + "'");
    if (c.args.size() < a->second.first || c.args.size() > a->second.second)
      fail("'" + c.verb + "' takes " + (a->second.second == SIZE_MAX ? "at least " : "") +
           std::to_string(a->second.first) +
           (a->second.second != a->second.first && a->second.second != SIZE_MAX
                ? " or " + std::to_string(a->second.second)
                : "") +
           " argument(s)");
    if (c.verb == "set" && !parameters.count(c.args[0]))
      fail("unknown parameter '" + c.args[0] + "'");
    if (c.verb == "set" && c.args[0] == "repair" && c.args[1] != "on" && c.args[1] != "off")
      fail("'repair' expects on or off, got '" + c.args[1] + "'");
    if (c.verb == "set" && c.args[0] != "strategy" && c.args[0] != "up" && c.args[0] != "repair" &&
        !((c.args[0] == "hollow" || c.args[0] == "scale") && c.args[1] == "off") &&
        !isNumber(c.args[1]))
      fail("'" + c.args[0] + "' expects a number, got '" + c.args[1] + "'");
    if (c.verb == "wait" && !c.args.empty() && c.args[0] != "drop")
      fail("'wait' expects nothing or drop");
    if (c.verb == "view" && !views.count(c.args[0]))
      fail("unknown view '" + c.args[0] + "'");
    if (c.verb == "field" && c.args[0] != "growing" && c.args[0] != "peeling" &&
        c.args[0] != "missed")
      fail("unknown field '" + c.args[0] + "'");
    if ((c.verb == "layer" || c.verb == "sample" || c.verb == "measure") && !isNumber(c.args[0]))
      fail("'" + c.verb + "' expects a number, got '" + c.args[0] + "'");
    if (c.verb == "measure" && c.args.size() > 1 && c.args[1] != "full")
      fail("'measure' expects a number of frames and optionally full");
    if ((c.verb == "needles" || c.verb == "timings" || c.verb == "failures") && c.args[0] != "on" &&
        c.args[0] != "off")
      fail("'" + c.verb + "' expects on or off");
    if (c.verb == "failure" && c.args[0] != "next" && c.args[0] != "previous")
      fail("'failure' expects next or previous");
    if (c.verb == "clip" && !(c.args.size() == 1 && c.args[0] == "off") &&
        !(c.args.size() == 2 && (c.args[0] == "x" || c.args[0] == "y" || c.args[0] == "z") &&
          isNumber(c.args[1])))
      fail("'clip' expects x, y or z and a distance in mm, or off");
    // The files a session opens are there before it starts, and no command creates folders:
    // both can be checked now rather than after minutes of planning.
    if (c.verb == "open")
      for (const std::string& model : c.args) {
        std::error_code ec;
        if (!std::filesystem::exists(model, ec))
          fail("'open': " + model + ": no such file");
        if (!std::filesystem::is_regular_file(model, ec))
          fail("'open': " + model + ": not a file");
        if (!core::isSupportedMeshFile(model))
          fail("'open': " + model + ": not a model file (expected " + core::kSupportedMeshFormats +
               ")");
      }
    if (c.verb == "export") {
      try {
        core::checkOutputFolder(c.args[0], "choose another folder");
      } catch (const core::Error& e) {
        fail("'export': " + e.describe());
      }
    }
    out.push_back(std::move(c));
  }
  return out;
}

} // namespace accrete::app
