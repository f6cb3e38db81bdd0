#include "accrete/render/context.h"
#include "accrete/render/renderer.h"
#include "accrete/render/shader_sources.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

namespace {

TEST(Shaders, EveryShaderIsEmbeddedAsGlsl330Core) {
  const auto names = accrete::render::shaderNames();
  for (const char* expected :
       {"background.vert", "background.frag", "mesh.vert", "voxel.vert", "lit.frag"})
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  for (std::string_view name : names) {
    const std::string_view source = accrete::render::shaderSource(name);
    EXPECT_EQ(source.rfind("#version 330 core\n", 0), 0u) << name;
  }
  EXPECT_TRUE(accrete::render::shaderSource("no_such.frag").empty());
}

// Needs OpenGL: compiles and links every program (the Renderer does so on construction).
TEST(Shaders, ProgramsCompileAndLink) {
  if (!accrete::render::headlessAvailable())
    GTEST_SKIP() << "no headless OpenGL context";
  auto context = accrete::render::createHeadlessContext();
  EXPECT_NO_THROW(accrete::render::Renderer(*context, {.width = 16, .height = 16}));
}

} // namespace
