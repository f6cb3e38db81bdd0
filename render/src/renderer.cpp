#include "accrete/render/renderer.h"

#include "accrete/render/shader_sources.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

namespace accrete::render {
namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string trimmedLog(std::string log) {
  while (!log.empty() && (log.back() == '\n' || log.back() == '\0' || log.back() == ' '))
    log.pop_back();
  return log;
}

// Compiles an embedded shader; defines (lines of "#define X") go right after its #version line,
// followed by a #line so that the driver's line numbers still match the file.
GLuint compileShader(GLenum stage, const std::string& name, const std::string& defines = {}) {
  const std::string_view source = shaderSource(name);
  if (source.empty())
    throw ShaderError(name + ": no such embedded shader");
  const size_t versionEnd = source.find('\n');
  if (source.rfind("#version", 0) != 0 || versionEnd == std::string_view::npos)
    throw ShaderError(name + ": must start with a #version line");
  const std::string_view version = source.substr(0, versionEnd + 1);
  const std::string_view body = source.substr(versionEnd + 1);
  const std::string prelude = defines.empty() ? std::string() : defines + "#line 2\n";
  const GLuint shader = glCreateShader(stage);
  const GLchar* texts[3] = {version.data(), prelude.data(), body.data()};
  const GLint lengths[3] = {GLint(version.size()), GLint(prelude.size()), GLint(body.size())};
  glShaderSource(shader, 3, texts, lengths);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint logLength = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &logLength);
    std::string log(size_t(std::max(logLength, 1)), '\0');
    glGetShaderInfoLog(shader, GLsizei(log.size()), nullptr, log.data());
    glDeleteShader(shader);
    throw ShaderError(name + ": compile error: " + trimmedLog(log));
  }
  return shader;
}

// A linked program with its uniform locations looked up once.
class Program {
public:
  Program() = default;
  Program(const std::string& vertexName, const std::string& fragmentName,
          const std::string& vertexDefines = {}) {
    const GLuint vertex = compileShader(GL_VERTEX_SHADER, vertexName, vertexDefines);
    GLuint fragment = 0;
    try {
      fragment = compileShader(GL_FRAGMENT_SHADER, fragmentName);
    } catch (...) {
      glDeleteShader(vertex);
      throw;
    }
    id_ = glCreateProgram();
    glAttachShader(id_, vertex);
    glAttachShader(id_, fragment);
    glLinkProgram(id_);
    glDetachShader(id_, vertex);
    glDetachShader(id_, fragment);
    glDeleteShader(vertex);
    glDeleteShader(fragment);
    GLint ok = GL_FALSE;
    glGetProgramiv(id_, GL_LINK_STATUS, &ok);
    if (!ok) {
      GLint logLength = 0;
      glGetProgramiv(id_, GL_INFO_LOG_LENGTH, &logLength);
      std::string log(size_t(std::max(logLength, 1)), '\0');
      glGetProgramInfoLog(id_, GLsizei(log.size()), nullptr, log.data());
      glDeleteProgram(id_);
      id_ = 0;
      throw ShaderError(vertexName + " + " + fragmentName + ": link error: " + trimmedLog(log));
    }
  }
  ~Program() {
    if (id_)
      glDeleteProgram(id_);
  }
  Program(Program&& other) noexcept : id_(other.id_), locations_(std::move(other.locations_)) {
    other.id_ = 0;
  }
  Program& operator=(Program&& other) noexcept {
    std::swap(id_, other.id_);
    std::swap(locations_, other.locations_);
    return *this;
  }

  void use() const { glUseProgram(id_); }
  // -1 for uniforms the compiler removed; glUniform ignores location -1.
  GLint location(const char* name) {
    auto it = locations_.find(name);
    if (it == locations_.end())
      it = locations_.emplace(name, glGetUniformLocation(id_, name)).first;
    return it->second;
  }
  void set(const char* name, int value) { glUniform1i(location(name), value); }
  void set(const char* name, float value) { glUniform1f(location(name), value); }
  void set(const char* name, const Eigen::Vector2f& v) {
    glUniform2f(location(name), v.x(), v.y());
  }
  void set(const char* name, const Eigen::Vector3f& v) {
    glUniform3f(location(name), v.x(), v.y(), v.z());
  }
  void set(const char* name, const Eigen::Vector4f& v) {
    glUniform4f(location(name), v.x(), v.y(), v.z(), v.w());
  }
  void set(const char* name, const Eigen::Matrix4f& m) {
    glUniformMatrix4fv(location(name), 1, GL_FALSE, m.data()); // Eigen is column-major, as GL
  }

private:
  GLuint id_ = 0;
  std::unordered_map<std::string, GLint> locations_;
};

struct GpuMesh {
  GLuint vao = 0, vertexBuffer = 0, indexBuffer = 0;
  GLsizei indexCount = 0;
  uint64_t generation = 0;

  void release() {
    if (vao) {
      glDeleteVertexArrays(1, &vao);
      glDeleteBuffers(1, &vertexBuffer);
      glDeleteBuffers(1, &indexBuffer);
    }
    *this = {};
  }

  // Uploads geometry when its generation differs from the one on the GPU.
  bool sync(const MeshGeometry& geometry) {
    if (vao && generation == geometry.generation)
      return false;
    if (!vao) {
      glGenVertexArrays(1, &vao);
      glGenBuffers(1, &vertexBuffer);
      glGenBuffers(1, &indexBuffer);
      glBindVertexArray(vao);
      glBindBuffer(GL_ARRAY_BUFFER, vertexBuffer);
      glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, indexBuffer);
      glEnableVertexAttribArray(0);
      glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
      glEnableVertexAttribArray(1);
      glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                            reinterpret_cast<const void*>(3 * sizeof(float)));
    }
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vertexBuffer);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(geometry.vertices.size() * sizeof(float)),
                 geometry.vertices.data(), GL_STATIC_DRAW);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(geometry.indices.size() * sizeof(uint32_t)),
                 geometry.indices.data(), GL_STATIC_DRAW);
    indexCount = GLsizei(geometry.indices.size());
    generation = geometry.generation;
    return true;
  }
};

struct GpuVoxels {
  GLuint vao = 0, faceBuffer = 0, scalarBuffer = 0;
  GLuint faceTexture = 0, scalarTexture = 0; // buffer-texture views for the pulled path
  GLsizei faceCount = 0;
  uint64_t geometryGeneration = 0, scalarGeneration = 0;

  void release() {
    if (vao) {
      glDeleteVertexArrays(1, &vao);
      glDeleteBuffers(1, &faceBuffer);
      glDeleteBuffers(1, &scalarBuffer);
      glDeleteTextures(1, &faceTexture);
      glDeleteTextures(1, &scalarTexture);
    }
    *this = {};
  }

  bool sync(const VoxelLayer& layer) {
    const bool geometryChanged = !vao || geometryGeneration != layer.geometryGeneration();
    const bool scalarsChanged = geometryChanged || scalarGeneration != layer.scalarGeneration();
    if (!vao) {
      glGenVertexArrays(1, &vao);
      glGenBuffers(1, &faceBuffer);
      glGenBuffers(1, &scalarBuffer);
      glGenTextures(1, &faceTexture);
      glGenTextures(1, &scalarTexture);
      glBindVertexArray(vao);
      glBindBuffer(GL_ARRAY_BUFFER, faceBuffer);
      glEnableVertexAttribArray(0);
      glVertexAttribIPointer(0, 4, GL_UNSIGNED_SHORT, sizeof(VoxelFace), nullptr);
      glVertexAttribDivisor(0, 1);
      glBindBuffer(GL_ARRAY_BUFFER, scalarBuffer);
      glEnableVertexAttribArray(1);
      glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, sizeof(float), nullptr);
      glVertexAttribDivisor(1, 1);
      glBindVertexArray(0);
    }
    if (geometryChanged) {
      glBindBuffer(GL_ARRAY_BUFFER, faceBuffer);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(layer.faces().size() * sizeof(VoxelFace)),
                   layer.faces().data(), GL_STATIC_DRAW);
      faceCount = GLsizei(layer.faces().size());
      geometryGeneration = layer.geometryGeneration();
    }
    if (scalarsChanged) {
      const auto& scalars = layer.faceScalars();
      glBindBuffer(GL_ARRAY_BUFFER, scalarBuffer);
      // Re-colouring keeps the size: update in place.
      if (!geometryChanged)
        glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(scalars.size() * sizeof(float)),
                        scalars.data());
      else
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(scalars.size() * sizeof(float)), scalars.data(),
                     GL_DYNAMIC_DRAW);
      scalarGeneration = layer.scalarGeneration();
    }
    if (geometryChanged) {
      // Re-attach after the stores were re-specified.
      glBindTexture(GL_TEXTURE_BUFFER, faceTexture);
      glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA16UI, faceBuffer);
      glBindTexture(GL_TEXTURE_BUFFER, scalarTexture);
      glTexBuffer(GL_TEXTURE_BUFFER, GL_R32F, scalarBuffer);
      glBindTexture(GL_TEXTURE_BUFFER, 0);
    }
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    return geometryChanged || scalarsChanged;
  }
};

} // namespace

struct Renderer::Impl {
  GlContext& context;
  RendererOptions options;
  int width = 0, height = 0;
  int samples = 1, maxSamples = 1;

  // Multisampled target (when samples > 1), resolved into the single-sample texture target.
  GLuint msaaFramebuffer = 0, msaaColor = 0, msaaDepth = 0;
  GLuint resolveFramebuffer = 0, resolveColor = 0, resolveDepth = 0;
  GLuint emptyVao = 0;

  Program background, mesh, voxelInstanced, voxelPulled;
  VoxelDrawPath voxelPath = VoxelDrawPath::Instanced;
  GLint maxTextureBufferSize = 0;
  GpuMesh platform;
  std::vector<GpuMesh> meshes;
  GpuVoxels voxels;
  RenderStats stats;

  Impl(GlContext& context, const RendererOptions& options) : context(context), options(options) {}

  void releaseTargets() {
    const GLuint framebuffers[] = {msaaFramebuffer, resolveFramebuffer};
    const GLuint renderbuffers[] = {msaaColor, msaaDepth, resolveDepth};
    glDeleteFramebuffers(2, framebuffers);
    glDeleteRenderbuffers(3, renderbuffers);
    glDeleteTextures(1, &resolveColor);
    msaaFramebuffer = msaaColor = msaaDepth = resolveFramebuffer = resolveColor = resolveDepth = 0;
  }

  static void checkFramebuffer(const char* what) {
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error(std::string("the renderer's ") + what +
                               " framebuffer is incomplete (status " + std::to_string(status) +
                               ")");
  }

  void createTargets(int newWidth, int newHeight) {
    if (newWidth <= 0 || newHeight <= 0)
      throw std::invalid_argument("renderer size must be positive");
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxSize);
    if (newWidth > maxSize || newHeight > maxSize)
      throw std::invalid_argument("renderer size exceeds GL_MAX_RENDERBUFFER_SIZE " +
                                  std::to_string(maxSize));
    releaseTargets();
    width = newWidth;
    height = newHeight;

    glGenTextures(1, &resolveColor);
    glBindTexture(GL_TEXTURE_2D, resolveColor);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glBindTexture(GL_TEXTURE_2D, 0);
    glGenFramebuffers(1, &resolveFramebuffer);
    glBindFramebuffer(GL_FRAMEBUFFER, resolveFramebuffer);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, resolveColor, 0);
    if (samples <= 1) {
      glGenRenderbuffers(1, &resolveDepth);
      glBindRenderbuffer(GL_RENDERBUFFER, resolveDepth);
      glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, resolveDepth);
    }
    checkFramebuffer("resolve");

    if (samples > 1) {
      glGenRenderbuffers(1, &msaaColor);
      glBindRenderbuffer(GL_RENDERBUFFER, msaaColor);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
      glGenRenderbuffers(1, &msaaDepth);
      glBindRenderbuffer(GL_RENDERBUFFER, msaaDepth);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width,
                                       height);
      glGenFramebuffers(1, &msaaFramebuffer);
      glBindFramebuffer(GL_FRAMEBUFFER, msaaFramebuffer);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaaColor);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msaaDepth);
      checkFramebuffer("multisampled");
    }
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    // Defined content before the first render (a window may blit right away).
    clearResolved();
  }

  void clearResolved() {
    glBindFramebuffer(GL_FRAMEBUFFER, resolveFramebuffer);
    const Eigen::Vector3f& c = options.backgroundBottom;
    glClearColor(c.x(), c.y(), c.z(), 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  void releaseSceneBuffers() {
    platform.release();
    for (GpuMesh& m : meshes)
      m.release();
    meshes.clear();
    voxels.release();
  }

  void drawMesh(GpuMesh& gpu) {
    glBindVertexArray(gpu.vao);
    glDrawElements(GL_TRIANGLES, gpu.indexCount, GL_UNSIGNED_INT, nullptr);
    stats.triangles += gpu.indexCount / 3;
  }

  void render(const Scene& scene, const Camera& camera) {
    stats = {};
    const auto uploadStart = Clock::now();
    if (scene.platform && scene.platform->visible)
      platform.sync(scene.platform->geometry());
    if (meshes.size() > scene.meshes.size()) {
      for (size_t m = scene.meshes.size(); m < meshes.size(); ++m)
        meshes[m].release();
    }
    meshes.resize(scene.meshes.size());
    for (size_t m = 0; m < scene.meshes.size(); ++m)
      if (scene.meshes[m].visible)
        meshes[m].sync(scene.meshes[m].geometry());
    if (scene.voxels && scene.voxels->visible)
      voxels.sync(*scene.voxels);
    stats.uploadMs = millisecondsSince(uploadStart);

    const auto drawStart = Clock::now();
    glBindFramebuffer(GL_FRAMEBUFFER, samples > 1 ? msaaFramebuffer : resolveFramebuffer);
    glViewport(0, 0, width, height);
    // Own every piece of state we rely on: a GUI draws ImGui with the same context.
    glDisable(GL_BLEND);
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_STENCIL_TEST);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    glFrontFace(GL_CCW);
    if (samples > 1)
      glEnable(GL_MULTISAMPLE);

    glDisable(GL_DEPTH_TEST);
    glDepthMask(GL_FALSE);
    glDisable(GL_CULL_FACE);
    background.use();
    background.set("uTopColor", options.backgroundTop);
    background.set("uBottomColor", options.backgroundBottom);
    glBindVertexArray(emptyVao);
    glDrawArrays(GL_TRIANGLES, 0, 3);

    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glClearDepth(1.0);
    glClear(GL_DEPTH_BUFFER_BIT);

    const float aspect = float(width) / float(height);
    const Eigen::Matrix4f viewProjection =
        camera.projection(aspect, scene.bounds()) * camera.view();
    // Lights follow the camera: the key from above-left behind the viewer, a weak fill from
    // the lower right, so every face orientation gets a distinct shade from any viewpoint.
    const Eigen::Vector3f back = -camera.forward(), right = camera.right(), up = camera.trueUp();
    const Eigen::Vector3f key = (-0.45f * right + 0.65f * up + 0.60f * back).normalized();
    const Eigen::Vector3f fill = (0.70f * right - 0.25f * up + 0.45f * back).normalized();
    const bool clip = scene.clipPlane.has_value();
    const Eigen::Vector4f clipPlane = clip ? *scene.clipPlane : Eigen::Vector4f::Zero();

    auto setCommon = [&](Program& program) {
      program.use();
      program.set("uViewProjection", viewProjection);
      program.set("uEye", camera.eye);
      program.set("uKeyLight", key);
      program.set("uFillLight", fill);
      program.set("uClipEnabled", clip ? 1 : 0);
      program.set("uClipPlane", clipPlane);
    };

    setCommon(mesh);
    mesh.set("uEdgeStrength", 0.0f);
    mesh.set("uClipEnabled", 0); // the plate stays whole in a cut view
    if (scene.platform && scene.platform->visible && platform.indexCount > 0) {
      glEnable(GL_CULL_FACE); // a closed convex slab: back faces are never visible
      glCullFace(GL_BACK);
      mesh.set("uColor", scene.platform->color);
      mesh.set("uSpecular", 0.04f);
      mesh.set("uGridSpacing", scene.platform->gridSpacing);
      mesh.set("uGridColor", scene.platform->gridColor);
      drawMesh(platform);
    }
    // Meshes are drawn two-sided: models may be open or mis-oriented, and cut views show inside.
    glDisable(GL_CULL_FACE);
    mesh.set("uGridSpacing", 0.0f);
    mesh.set("uClipEnabled", clip ? 1 : 0);
    if (clip)
      glEnable(GL_CLIP_DISTANCE0);
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
      const MeshLayer& layer = scene.meshes[m];
      if (!layer.visible || meshes[m].indexCount == 0)
        continue;
      mesh.set("uColor", layer.color);
      mesh.set("uSpecular", layer.specular);
      drawMesh(meshes[m]);
    }
    glDisable(GL_CLIP_DISTANCE0);

    if (scene.voxels && scene.voxels->visible && voxels.faceCount > 0) {
      const VoxelLayer& layer = *scene.voxels;
      glEnable(GL_CULL_FACE); // exposed faces look outward; the back ones are hidden anyway
      glCullFace(GL_BACK);
      // The pulled path needs every face record within one buffer texture.
      const bool pulled =
          voxelPath == VoxelDrawPath::Pulled && voxels.faceCount <= maxTextureBufferSize &&
          int64_t(voxels.faceCount) * 6 <= int64_t(std::numeric_limits<GLsizei>::max());
      Program& voxel = pulled ? voxelPulled : voxelInstanced;
      setCommon(voxel);
      voxel.set("uOrigin", layer.origin());
      voxel.set("uWidth", layer.width());
      voxel.set("uRange", Eigen::Vector2f(layer.range.min, layer.range.max));
      voxel.set("uColormap", int(layer.colormap));
      voxel.set("uSpecular", 0.0f);
      voxel.set("uEdgeStrength", layer.edgeStrength);
      voxel.set("uGridSpacing", 0.0f);
      if (pulled) {
        voxel.set("uFaces", 0);
        voxel.set("uScalars", 1);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_BUFFER, voxels.faceTexture);
        glActiveTexture(GL_TEXTURE1);
        glBindTexture(GL_TEXTURE_BUFFER, voxels.scalarTexture);
        glBindVertexArray(emptyVao);
        glDrawArrays(GL_TRIANGLES, 0, 6 * voxels.faceCount);
        glBindTexture(GL_TEXTURE_BUFFER, 0);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_BUFFER, 0);
      } else {
        glBindVertexArray(voxels.vao);
        glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, voxels.faceCount);
      }
      stats.voxelFaces = voxels.faceCount;
      glDisable(GL_CULL_FACE);
    }
    glBindVertexArray(0);
    glUseProgram(0);

    if (samples > 1) {
      glBindFramebuffer(GL_READ_FRAMEBUFFER, msaaFramebuffer);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolveFramebuffer);
      glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (options.finishForTiming)
      glFinish();
    stats.drawMs = millisecondsSince(drawStart);
  }

  Image readPixels() const {
    Image image(width, height);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, resolveFramebuffer);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    std::vector<uint8_t> bottomUp(image.rgb.size());
    glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, bottomUp.data());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    // GL rows run bottom to top; Image rows top to bottom.
    const size_t row = size_t(3) * size_t(width);
    for (int y = 0; y < height; ++y)
      std::memcpy(image.rgb.data() + size_t(y) * row,
                  bottomUp.data() + size_t(height - 1 - y) * row, row);
    return image;
  }
};

Renderer::Renderer(GlContext& context, const RendererOptions& options)
    : impl_(std::make_unique<Impl>(context, options)) {
  context.makeCurrent();
  if (epoxy_gl_version() < 33 || !epoxy_is_desktop_gl())
    throw ContextUnavailable("the renderer needs desktop OpenGL 3.3, got " +
                             describeCurrentContext());
  GLint maxSamples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
  impl_->maxSamples = std::max(1, int(maxSamples));
  impl_->samples = std::clamp(options.samples, 1, impl_->maxSamples);

  impl_->background = Program("background.vert", "background.frag");
  impl_->mesh = Program("mesh.vert", "lit.frag");
  impl_->voxelInstanced = Program("voxel.vert", "lit.frag");
  impl_->voxelPulled = Program("voxel.vert", "lit.frag", "#define VOXEL_PULLED 1\n");
  glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &impl_->maxTextureBufferSize);
  impl_->voxelPath = options.voxelPath;
  if (impl_->voxelPath == VoxelDrawPath::Automatic) {
    const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const std::string renderer = name ? name : "";
    const bool software = renderer.find("llvmpipe") != std::string::npos ||
                          renderer.find("softpipe") != std::string::npos ||
                          renderer.find("SwiftShader") != std::string::npos;
    impl_->voxelPath = software ? VoxelDrawPath::Pulled : VoxelDrawPath::Instanced;
  }
  glGenVertexArrays(1, &impl_->emptyVao);
  impl_->createTargets(options.width, options.height);
}

Renderer::~Renderer() {
  impl_->releaseSceneBuffers();
  impl_->releaseTargets();
  glDeleteVertexArrays(1, &impl_->emptyVao);
  // Programs release themselves in Impl's destructor, with the context still current.
}

void Renderer::resize(int width, int height) {
  if (width != impl_->width || height != impl_->height)
    impl_->createTargets(width, height);
}

void Renderer::setSamples(int samples) {
  samples = std::clamp(samples, 1, impl_->maxSamples);
  if (samples == impl_->samples)
    return;
  impl_->samples = samples;
  impl_->createTargets(impl_->width, impl_->height);
}

int Renderer::samples() const {
  return impl_->samples;
}

int Renderer::width() const {
  return impl_->width;
}
int Renderer::height() const {
  return impl_->height;
}

void Renderer::render(const Scene& scene, const Camera& camera) {
  impl_->render(scene, camera);
}

Image Renderer::readPixels() const {
  return impl_->readPixels();
}

unsigned int Renderer::colorTexture() const {
  return impl_->resolveColor;
}
unsigned int Renderer::framebuffer() const {
  return impl_->resolveFramebuffer;
}

void Renderer::blitToDefaultFramebuffer(int width, int height) const {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, impl_->resolveFramebuffer);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glDisable(GL_SCISSOR_TEST);
  const bool sameSize = width == impl_->width && height == impl_->height;
  glBlitFramebuffer(0, 0, impl_->width, impl_->height, 0, 0, width, height, GL_COLOR_BUFFER_BIT,
                    sameSize ? GL_NEAREST : GL_LINEAR);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

const RenderStats& Renderer::lastStats() const {
  return impl_->stats;
}
VoxelDrawPath Renderer::voxelPath() const {
  return impl_->voxelPath;
}
GlContext& Renderer::context() const {
  return impl_->context;
}

void Renderer::releaseSceneBuffers() {
  impl_->releaseSceneBuffers();
}

} // namespace accrete::render
