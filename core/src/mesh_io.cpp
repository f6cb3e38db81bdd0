#include "accrete/core/mesh_io.h"

#include "accrete/core/errors.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <system_error>
#include <unordered_map>

namespace accrete::core {

namespace {

std::string lowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext.empty() ? ext : ext.substr(1);
}

// Assimp's messages can span lines and carry a prefix per importer; keep one clean line.
std::string oneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r' || c == '\t')
      c = ' ';
  text.erase(
      std::unique(text.begin(), text.end(), [](char a, char b) { return a == ' ' && b == ' '; }),
      text.end());
  while (!text.empty() && (text.back() == ' ' || text.back() == '.'))
    text.pop_back();
  return text;
}

// Key for the exact weld: the bit patterns of the coordinates, with -0 read as +0.
struct PositionKey {
  std::array<uint32_t, 3> bits;
  bool operator==(const PositionKey&) const = default;
};

struct PositionKeyHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = 0x9E3779B97F4A7C15ull;
    for (uint32_t b : k.bits)
      h = (h ^ b) * 0xBF58476D1CE4E5B9ull;
    return static_cast<size_t>(h ^ (h >> 31));
  }
};

PositionKey keyOf(const aiVector3D& p) {
  PositionKey key;
  const float c[3] = {p.x, p.y, p.z};
  for (int i = 0; i < 3; ++i)
    key.bits[i] = std::bit_cast<uint32_t>(c[i] == 0.0f ? 0.0f : c[i]);
  return key;
}

void checkReadable(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw Error("no such file", name);
  if (std::filesystem::is_directory(status))
    throw Error("is a directory, not a mesh file", name);
  if (!std::filesystem::is_regular_file(status))
    throw Error("is not a regular file", name);
  std::ifstream probe(path, std::ios::binary);
  if (!probe)
    throw Error(std::string("cannot open: ") + std::strerror(errno), name);
  if (std::filesystem::file_size(path, ec) == 0 && !ec)
    throw Error("file is empty", name);
}

// Binary STL carries its triangle count in the header: check it against the file's size, which
// assimp reports only as "failed to determine STL storage representation".
std::string triangleLimitMessage(uint64_t count, int64_t limit) {
  return std::to_string(count) + " triangles exceed the limit of " + std::to_string(limit) +
         " (--max-triangles)";
}

void checkStl(const std::filesystem::path& path, const std::string& name, int64_t maxTriangles) {
  std::ifstream in(path, std::ios::binary);
  char head[84] = {};
  in.read(head, sizeof head);
  const std::streamsize got = in.gcount();
  std::string start(head, size_t(std::min<std::streamsize>(got, 80)));
  const size_t first = start.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && start.compare(first, 5, "solid") == 0) {
    // ASCII unless it is a binary file whose header happens to begin with "solid": its first
    // facet, or its end when it has none, comes early (a bounded look, not the whole file).
    std::string text(size_t(1) << 20, '\0');
    in.read(text.data(), std::streamsize(text.size()));
    text.resize(size_t(in.gcount()));
    if (text.find("facet") != std::string::npos || text.find("endsolid") != std::string::npos)
      return;
  }
  const uint64_t size = std::filesystem::file_size(path);
  if (got < 84)
    throw Error("not an STL file (" + std::to_string(size) + " bytes)", name);
  uint32_t count = 0;
  std::memcpy(&count, head + 80, 4);
  const uint64_t held = (size - 84) / 50;
  if (held < count)
    throw Error("binary STL is truncated or corrupt (header says " + std::to_string(count) +
                    " triangles, the file holds " + std::to_string(held) + ")",
                name);
  if (maxTriangles > 0 && count > uint64_t(maxTriangles))
    throw Error(triangleLimitMessage(count, maxTriangles), name);
}

// Assimp names the file in its messages; we name it once, in front.
std::string withoutPath(std::string message, const std::string& name) {
  for (const std::string& needle : {" for " + name, " file " + name, " " + name, name}) {
    for (size_t at = message.find(needle); at != std::string::npos; at = message.find(needle))
      message.erase(at, needle.size());
  }
  return oneLine(message);
}

} // namespace

bool isSupportedMeshFile(const std::filesystem::path& path) {
  const std::string ext = lowerExtension(path);
  return ext == "stl" || ext == "obj" || ext == "ply" || ext == "off" || ext == "3mf";
}

TriangleMesh readMeshFile(const std::filesystem::path& path, MeshFileStats* stats,
                          int64_t maxTriangles) {
  const std::string name = path.string();
  checkReadable(path);
  if (!isSupportedMeshFile(path))
    throw Error("unsupported file type '" + path.extension().string() + "' (expected " +
                    kSupportedMeshFormats + ")",
                name);

  if (lowerExtension(path) == "stl")
    checkStl(path, name, maxTriangles);

  Assimp::Importer importer;
  // Points and lines are not part of a solid; drop them rather than fail on mixed files.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_Triangulate | aiProcess_PreTransformVertices |
                         aiProcess_SortByPType | aiProcess_ValidateDataStructure;
  const aiScene* scene = nullptr;
  try {
    scene = importer.ReadFile(name, flags);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) { // assimp reports by its return value; some readers throw
    throw LibraryError(std::string("assimp could not read it: ") + e.what(), name);
  }
  if (scene == nullptr) {
    const std::string reason = withoutPath(importer.GetErrorString(), name);
    const std::string what =
        lowerExtension(path) == "3mf" ? "not a readable 3MF package" : "cannot read mesh";
    throw Error(reason.empty() ? what : what + ": " + reason, name);
  }
  if (maxTriangles > 0) {
    uint64_t faces = 0;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m)
      faces += scene->mMeshes[m]->mNumFaces;
    if (faces > uint64_t(maxTriangles))
      throw Error(triangleLimitMessage(faces, maxTriangles), name);
  }

  TriangleMesh mesh;
  MeshFileStats local;
  local.format = lowerExtension(path);
  std::unordered_map<PositionKey, int32_t, PositionKeyHash> welded;
  std::vector<int32_t> remap;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* in = scene->mMeshes[m];
    if ((in->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0)
      continue;
    local.fileVertices += in->mNumVertices;
    remap.assign(in->mNumVertices, -1);
    for (unsigned v = 0; v < in->mNumVertices; ++v) {
      const aiVector3D& p = in->mVertices[v];
      auto [it, inserted] =
          welded.try_emplace(keyOf(p), static_cast<int32_t>(mesh.vertices.size()));
      if (inserted)
        mesh.vertices.emplace_back(p.x, p.y, p.z);
      remap[v] = it->second;
    }
    for (unsigned f = 0; f < in->mNumFaces; ++f) {
      const aiFace& face = in->mFaces[f];
      if (face.mNumIndices != 3)
        continue;
      ++local.fileTriangles;
      std::array<int32_t, 3> t;
      for (int c = 0; c < 3; ++c) {
        if (face.mIndices[c] >= in->mNumVertices)
          throw Error("triangle refers to a vertex that does not exist", name);
        t[c] = remap[face.mIndices[c]];
      }
      // A triangle whose corners weld together has no area and no edges of its own.
      if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) {
        ++local.droppedTriangles;
        continue;
      }
      mesh.triangles.push_back(t);
    }
  }
  if (mesh.triangles.empty())
    throw Error("file has no triangles", name);
  if (stats)
    *stats = local;
  return mesh;
}

} // namespace accrete::core
