#include "accrete/core/mesh_io.h"

#include "accrete/core/child_process.h"
#include "accrete/core/errors.h"
#include "accrete/core/progress.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <unzip.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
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

// Assimp's PLY reader loops forever or reads out of bounds on some malformed headers (a
// 144-byte file hung it); the header is checked here first, as the PLY format defines it, and
// its element counts against what the file can hold.
void checkPly(const std::filesystem::path& path, const std::string& name) {
  std::ifstream in(path, std::ios::binary);
  auto fail = [&](const std::string& why) { throw Error("not a valid PLY file: " + why, name); };
  auto sizeOf = [](const std::string& type) -> int {
    static const std::pair<const char*, int> types[] = {
        {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
        {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
        {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
    for (const auto& [n, bytes] : types)
      if (type == n)
        return bytes;
    return 0;
  };
  std::string line;
  int64_t headerBytes = 0;
  auto next = [&](int number) {
    if (!std::getline(in, line))
      fail("the header has no end_header");
    headerBytes += int64_t(line.size()) + 1;
    if (headerBytes > (int64_t(1) << 16))
      fail("the header is longer than 64 KB");
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    for (unsigned char c : line)
      if (c < 0x20 || c > 0x7e)
        fail("header line " + std::to_string(number) + " is not text");
  };
  next(1);
  if (line != "ply")
    fail("it does not begin with 'ply'");
  next(2);
  std::istringstream format(line);
  std::string keyword, encoding, version, extra;
  format >> keyword >> encoding >> version;
  if (keyword != "format" || version != "1.0" || (format >> extra) ||
      (encoding != "ascii" && encoding != "binary_little_endian" &&
       encoding != "binary_big_endian"))
    fail("line 2 is not a PLY format line");
  const bool binary = encoding != "ascii";
  int64_t minimumBytes = 0; // the least the body can be, rows at their smallest
  // A binary row holds each property's bytes (a list its count at least); an ASCII row a digit
  // and a separator per property at least.
  int64_t count = -1, rowBytes = 0, properties = 0;
  auto closeElement = [&] {
    if (count > 0)
      minimumBytes += count * (binary ? rowBytes : 2 * properties);
  };
  for (int number = 3;; ++number) {
    next(number);
    std::istringstream words(line);
    words >> keyword;
    const std::string where = "header line " + std::to_string(number);
    if (line == "end_header")
      break;
    if (keyword == "comment" || keyword == "obj_info")
      continue;
    if (keyword == "element") {
      closeElement();
      std::string elementName;
      if (!(words >> elementName >> count) || count < 0 || (words >> extra))
        fail(where + " is not an element with a count");
      if (count > (int64_t(1) << 40))
        fail(where + " claims " + std::to_string(count) + " rows");
      rowBytes = properties = 0;
    } else if (keyword == "property" && count >= 0) {
      ++properties;
      std::string type, countType, indexType, propertyName;
      if (!(words >> type))
        fail(where + " is not a property");
      if (type == "list") {
        if (!(words >> countType >> indexType >> propertyName) || (words >> extra) ||
            sizeOf(countType) == 0 || sizeOf(indexType) == 0 || countType == "float" ||
            countType == "float32" || countType == "double" || countType == "float64")
          fail(where + " is not a list property");
        rowBytes += sizeOf(countType);
      } else {
        if (!(words >> propertyName) || (words >> extra) || sizeOf(type) == 0)
          fail(where + " is not a property of a known type");
        rowBytes += sizeOf(type);
      }
    } else {
      fail(where + " is not part of a PLY header");
    }
  }
  closeElement();
  const int64_t size = int64_t(std::filesystem::file_size(path));
  if (minimumBytes > size - headerBytes)
    fail("its elements need more than the file holds (truncated?)");
}

// Assimp's 3MF reader aborts the process (an assertion) when the package's root part cannot be
// read, as with a damaged archive. The package is checked here first: a zip whose every part
// reads back with its checksum, and whose root relationships name parts it holds.
void check3mf(const std::filesystem::path& path, const std::string& name) {
  auto fail = [&](const std::string& why) {
    throw Error("not a readable 3MF package: " + why, name);
  };
  unzFile zip = unzOpen64(path.c_str());
  if (zip == nullptr)
    fail("not a zip archive");
  struct Closer {
    unzFile zip;
    ~Closer() { unzClose(zip); }
  } closer{zip};
  std::vector<std::string> parts;
  std::string relationships;
  std::vector<char> block(size_t(1) << 16);
  uint64_t expanded = 0;
  for (int at = unzGoToFirstFile(zip); at != UNZ_END_OF_LIST_OF_FILE; at = unzGoToNextFile(zip)) {
    if (at != UNZ_OK)
      fail("its directory is damaged");
    unz_file_info64 info;
    char entry[1024];
    if (unzGetCurrentFileInfo64(zip, &info, entry, sizeof entry, nullptr, 0, nullptr, 0) != UNZ_OK)
      fail("its directory is damaged");
    const std::string part = entry;
    expanded += info.uncompressed_size;
    if (expanded > (uint64_t(1) << 32))
      fail("it expands to more than 4 GB");
    if (unzOpenCurrentFile(zip) != UNZ_OK)
      fail("part '" + part + "' cannot be opened");
    const bool isRelationships = part == "_rels/.rels";
    int got = 0;
    uint64_t read = 0;
    while ((got = unzReadCurrentFile(zip, block.data(), unsigned(block.size()))) > 0) {
      read += uint64_t(got);
      if (isRelationships && relationships.size() < (size_t(1) << 20))
        relationships.append(block.data(), size_t(got));
    }
    // Closing checks the part's CRC, but only once it has been read to its stated size.
    if (unzCloseCurrentFile(zip) != UNZ_OK || got < 0 || read != info.uncompressed_size)
      fail("part '" + part + "' is damaged");
    parts.push_back(part);
  }
  if (relationships.empty())
    fail("it has no _rels/.rels");
  // Every relationship's target, however it is quoted, must be a part of the package.
  for (size_t at = relationships.find("Target"); at != std::string::npos;
       at = relationships.find("Target", at + 6)) {
    size_t q = at + 6;
    while (q < relationships.size() && std::isspace(static_cast<unsigned char>(relationships[q])))
      ++q;
    if (q >= relationships.size() || relationships[q] != '=')
      continue;
    ++q;
    while (q < relationships.size() && std::isspace(static_cast<unsigned char>(relationships[q])))
      ++q;
    if (q >= relationships.size() || (relationships[q] != '"' && relationships[q] != '\''))
      fail("a relationship's target is not quoted");
    const size_t end = relationships.find(relationships[q], q + 1);
    if (end == std::string::npos)
      fail("a relationship's target is not closed");
    std::string target = relationships.substr(q + 1, end - q - 1);
    target.erase(0, target.find_first_not_of('/'));
    if (std::find(parts.begin(), parts.end(), target) == parts.end())
      fail("a relationship names a part it does not hold ('" + target + "')");
  }
}

// What assimp read, as plain arrays: each mesh's vertices and its triangles' corners.
struct ImportedScene {
  struct Part {
    bool triangles = false;        // the mesh has triangles (assimp's primitive types)
    std::vector<float> xyz;        // 3 per vertex
    uint64_t faces = 0;            // faces of any kind, as the triangle limit counts them
    std::vector<uint32_t> corners; // 3 per triangle
  };
  std::vector<Part> parts;
};

// Runs assimp on the file in this process. Throws Error (assimp refused it) or LibraryError.
ImportedScene importHere(const std::string& name, const std::string& extension) {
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
    std::string reason = withoutPath(importer.GetErrorString(), name);
    if (reason.find("bad_alloc") != std::string::npos) // the bound set in importIsolated
      reason = "reading it takes more memory than a file of its size can need (is it damaged?)";
    const std::string what = extension == "3mf" ? "not a readable 3MF package" : "cannot read mesh";
    throw Error(reason.empty() ? what : what + ": " + reason, name);
  }
  ImportedScene out;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* in = scene->mMeshes[m];
    ImportedScene::Part& part = out.parts.emplace_back();
    part.faces = in->mNumFaces;
    part.triangles = (in->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) != 0;
    if (!part.triangles)
      continue;
    part.xyz.reserve(size_t(in->mNumVertices) * 3);
    for (unsigned v = 0; v < in->mNumVertices; ++v)
      part.xyz.insert(part.xyz.end(), {in->mVertices[v].x, in->mVertices[v].y, in->mVertices[v].z});
    for (unsigned f = 0; f < in->mNumFaces; ++f)
      if (in->mFaces[f].mNumIndices == 3)
        part.corners.insert(part.corners.end(), in->mFaces[f].mIndices, in->mFaces[f].mIndices + 3);
  }
  return out;
}

// Assimp as Debian builds it aborts the process on its internal assertions, and some of its
// readers crash or loop forever on damaged files (found by fuzzing each format). So it reads in
// a child process of its own, which only runs assimp and sends back what it read.
ImportedScene importIsolated(const std::string& name, const std::string& extension,
                             uint64_t fileBytes, const Progress* progress) {
  // A damaged file can make assimp allocate without bound (4.6 GB and 21 s for a 300-byte PLY
  // whose face list is cut short): the child may allocate what a real file of this size needs,
  // with room to spare, on top of what it holds already.
  // Its slowest readers take about 0.1 s a megabyte (an ASCII OBJ); one that loops on a damaged
  // file is stopped at ten times that and 10 s more.
  const ChildLimits limits{(uint64_t(2) << 30) + 16 * fileBytes, 10 + fileBytes / (1 << 20)};
  return computeInChild<ImportedScene>(
      [&] { return importHere(name, extension); },
      [](const ImportedScene& scene, ChildPipe& pipe) {
        const uint64_t parts = scene.parts.size();
        bool sent = pipe.write(&parts, sizeof parts);
        for (const ImportedScene::Part& part : scene.parts) {
          const char triangles = part.triangles ? 1 : 0;
          sent = sent && pipe.write(&triangles, 1) && pipe.write(&part.faces, 8) &&
                 pipe.writeVector(part.xyz) && pipe.writeVector(part.corners);
        }
        return sent;
      },
      [](ChildPipe& pipe, ImportedScene& scene) {
        uint64_t parts = 0;
        bool complete = pipe.read(&parts, sizeof parts) && parts < (uint64_t(1) << 24);
        for (uint64_t m = 0; complete && m < parts; ++m) {
          ImportedScene::Part& part = scene.parts.emplace_back();
          char triangles = 0;
          complete = pipe.read(&triangles, 1) && pipe.read(&part.faces, 8) &&
                     pipe.readVector(part.xyz) && pipe.readVector(part.corners);
          part.triangles = triangles != 0;
        }
        return complete;
      },
      "assimp", "reading it", limits, progress, name);
}

} // namespace

bool isSupportedMeshFile(const std::filesystem::path& path) {
  const std::string ext = lowerExtension(path);
  return ext == "stl" || ext == "obj" || ext == "ply" || ext == "off" || ext == "3mf";
}

TriangleMesh readMeshFile(const std::filesystem::path& path, MeshFileStats* stats,
                          int64_t maxTriangles, Progress* progress) {
  const std::string name = path.string();
  checkReadable(path);
  if (!isSupportedMeshFile(path))
    throw Error("unsupported file type '" + path.extension().string() + "' (expected " +
                    kSupportedMeshFormats + ")",
                name);

  const std::string extension = lowerExtension(path);
  if (extension == "stl")
    checkStl(path, name, maxTriangles);
  else if (extension == "ply")
    checkPly(path, name);
  else if (extension == "3mf")
    check3mf(path, name);

  const ImportedScene scene =
      importIsolated(name, extension, std::filesystem::file_size(path), progress);
  if (maxTriangles > 0) {
    uint64_t faces = 0;
    for (const ImportedScene::Part& part : scene.parts)
      faces += part.faces;
    if (faces > uint64_t(maxTriangles))
      throw Error(triangleLimitMessage(faces, maxTriangles), name);
  }

  TriangleMesh mesh;
  MeshFileStats local;
  local.format = lowerExtension(path);
  std::unordered_map<PositionKey, int32_t, PositionKeyHash> welded;
  std::vector<int32_t> remap;
  for (const ImportedScene::Part& in : scene.parts) {
    if (!in.triangles)
      continue;
    const size_t vertices = in.xyz.size() / 3;
    local.fileVertices += int64_t(vertices);
    remap.assign(vertices, -1);
    for (size_t v = 0; v < vertices; ++v) {
      const aiVector3D p(in.xyz[3 * v], in.xyz[3 * v + 1], in.xyz[3 * v + 2]);
      auto [it, inserted] =
          welded.try_emplace(keyOf(p), static_cast<int32_t>(mesh.vertices.size()));
      if (inserted)
        mesh.vertices.emplace_back(p.x, p.y, p.z);
      remap[v] = it->second;
    }
    for (size_t f = 0; f + 3 <= in.corners.size(); f += 3) {
      ++local.fileTriangles;
      std::array<int32_t, 3> t;
      for (int c = 0; c < 3; ++c) {
        if (in.corners[f + size_t(c)] >= vertices)
          throw Error("triangle refers to a vertex that does not exist", name);
        t[size_t(c)] = remap[in.corners[f + size_t(c)]];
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
