// A plan folder's file as `accrete verify`, `accrete render` and the window read it back. Every
// failure must be an Error naming the file; anything else escaping, a crash or a sanitizer
// report is a finding. ACCRETE_FUZZ_PLAN_FILE names the file being fuzzed.
#include "fuzz_input.h"

#include "accrete/core/errors.h"
#include "accrete/core/plan_io.h"
#include "accrete/core/table_gcode.h"
#include "accrete/core/urscript.h"
#include "accrete/core/verify.h"

#include <sstream>
#include <string>

namespace {

using namespace accrete::core;

void readFile(const uint8_t* data, size_t size) {
  const std::string file = ACCRETE_FUZZ_PLAN_FILE;
  const std::filesystem::path path = accrete::fuzz::writeInput(data, size, file);
  if (file == "report.json") {
    // Only report.json is in the folder: verify reads the whole report before the first file
    // it lacks.
    try {
      readVerifyInput(accrete::fuzz::inputFolder());
    } catch (const Error&) {
    }
  } else if (file == "voxels.ply") {
    VoxelGrid grid;
    std::vector<int32_t> layer, peel;
    std::vector<uint8_t> shadowed;
    readVoxelsPly(path, grid, &layer, &peel, &shadowed);
  } else if (file == "layers.ply") {
    const std::vector<WorkingSurface> layers = readLayersPly(path);
    boundaryEdges(layers);
  } else if (file == "toolpaths.csv") {
    readToolpathsCsv(path, 0.4);
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    readToolpathRows(in, file);
  } else if (file == "joints.csv") {
    readJointsCsv(path);
  } else if (file == "robot.script") {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    readUrScript(in, file);
  } else if (file == "print.gcode") {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    readGcode(in, GcodeOptions{});
  }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    readFile(data, size);
  } catch (const Error&) {
  }
  return 0;
}
