// Writes the bundled default model: make_default_model <out.stl>
#include "shapes.h"

#include "accrete/core/mesh_validation.h"

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_default_model OUT.stl\n");
    return 2;
  }
  accrete::core::TriangleMesh hook = accrete::test::makeHook();
  const accrete::core::OrientResult r = accrete::core::validateSolid(hook, "hook");
  accrete::test::writeStlBinary(hook, argv[1]);
  std::printf("%s: %zu vertices, %zu triangles, %.1f mm^3, %lld flipped\n", argv[1],
              hook.vertices.size(), hook.triangles.size(), r.volume,
              static_cast<long long>(r.flippedComponents));
  return 0;
}
