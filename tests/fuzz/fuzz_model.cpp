// A model file as a user gives it, through everything `accrete plan` does before voxelizing:
// reading (assimp and our STL checks), welding, validation, orientation and placement; and
// --repair where loading says it may help. Every failure must be an Error (one line naming the
// file); anything else escaping, a crash or a sanitizer report is a finding.
// ACCRETE_FUZZ_EXTENSION names the format the file is read as (".stl", ".obj", ...).
#include "fuzz_input.h"

#include "accrete/core/errors.h"
#include "accrete/core/model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace accrete::core;
  const std::filesystem::path path =
      accrete::fuzz::writeInput(data, size, "model" ACCRETE_FUZZ_EXTENSION);
  LoadOptions options;
  // A plan holds about 360 bytes a triangle; the fuzzer's inputs stay far below this, and a
  // file claiming more must be refused before it is read.
  options.maxTriangles = 100'000;
  try {
    loadModel(path, options);
  } catch (const RepairableError&) {
    options.repair = true;
    try {
      loadModel(path, options);
    } catch (const Error&) {
    }
  } catch (const Error&) {
  }
  return 0;
}
