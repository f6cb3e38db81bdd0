#include "accrete/core/ply.h"

#include "accrete/core/errors.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>

static_assert(std::endian::native == std::endian::little, "PLY output assumes little-endian");

namespace accrete::core {

namespace {

const char* typeName(const PlyColumn& column) {
  switch (column.index()) {
  case 0:
    return "float";
  case 1:
    return "double";
  case 2:
    return "int";
  default:
    return "uchar";
  }
}

size_t typeSize(const PlyColumn& column) {
  return std::visit(
      [](const auto& v) { return sizeof(typename std::decay_t<decltype(v)>::value_type); }, column);
}

size_t columnSize(const PlyColumn& column) {
  return std::visit([](const auto& v) { return v.size(); }, column);
}

} // namespace

const PlyElement* PlyFile::find(const std::string& name) const {
  for (const PlyElement& e : elements)
    if (e.name == name)
      return &e;
  return nullptr;
}

void writePly(const PlyFile& ply, const std::filesystem::path& path) {
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\n";
  for (const std::string& c : ply.comments)
    header << "comment " << c << "\n";
  for (const PlyElement& e : ply.elements) {
    header << "element " << e.name << " " << e.count << "\n";
    for (const PlyProperty& p : e.properties) {
      ACCRETE_ASSERT(int64_t(columnSize(p.values)) == e.count, "PLY column length");
      header << "property " << typeName(p.values) << " " << p.name << "\n";
    }
    if (!e.triangles.empty()) {
      ACCRETE_ASSERT(int64_t(e.triangles.size()) == e.count, "PLY face count");
      header << "property list uchar int vertex_indices\n";
    }
  }
  header << "end_header\n";

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out)
    throw Error(std::string("cannot write: ") + std::strerror(errno), path.string());
  const std::string text = header.str();
  out.write(text.data(), std::streamsize(text.size()));

  // Rows are interleaved; assemble them in blocks to keep the writes large.
  std::vector<char> block;
  for (const PlyElement& e : ply.elements) {
    size_t rowSize = e.triangles.empty() ? 0 : 1 + 3 * sizeof(int32_t);
    for (const PlyProperty& p : e.properties)
      rowSize += typeSize(p.values);
    constexpr int64_t kRowsPerBlock = 65536;
    for (int64_t start = 0; start < e.count; start += kRowsPerBlock) {
      const int64_t end = std::min(e.count, start + kRowsPerBlock);
      block.resize(size_t(end - start) * rowSize);
      char* cursor = block.data();
      for (int64_t r = start; r < end; ++r) {
        for (const PlyProperty& p : e.properties)
          std::visit(
              [&](const auto& v) {
                std::memcpy(cursor, &v[size_t(r)], sizeof v[0]);
                cursor += sizeof v[0];
              },
              p.values);
        if (!e.triangles.empty()) {
          *cursor++ = 3;
          std::memcpy(cursor, e.triangles[size_t(r)].data(), 3 * sizeof(int32_t));
          cursor += 3 * sizeof(int32_t);
        }
      }
      out.write(block.data(), std::streamsize(block.size()));
    }
  }
  out.flush();
  if (!out)
    throw Error(std::string("cannot write: ") + std::strerror(errno), path.string());
}

PlyFile readPly(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error("cannot open", name);
  auto fail = [&](const std::string& why) -> PlyFile { throw Error(why, name); };

  PlyFile ply;
  std::string line;
  if (!std::getline(in, line) || line != "ply")
    return fail("not a PLY file");
  if (!std::getline(in, line) || line != "format binary_little_endian 1.0")
    return fail("not a binary little-endian PLY file");
  struct Layout {
    std::vector<std::string> types;
    bool list = false;
  };
  std::vector<Layout> layouts;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "comment") {
      ply.comments.push_back(line.size() > 8 ? line.substr(8) : "");
    } else if (keyword == "element") {
      PlyElement e;
      words >> e.name >> e.count;
      if (!words || e.count < 0)
        return fail("bad element line '" + line + "'");
      ply.elements.push_back(std::move(e));
      layouts.emplace_back();
    } else if (keyword == "property" && !ply.elements.empty()) {
      std::string type, propertyName;
      words >> type;
      if (type == "list") {
        std::string countType, indexType;
        words >> countType >> indexType >> propertyName;
        if (countType != "uchar" || indexType != "int")
          return fail("unsupported list property '" + line + "'");
        layouts.back().list = true;
        continue;
      }
      words >> propertyName;
      PlyProperty p{propertyName, {}};
      if (type == "float")
        p.values = std::vector<float>();
      else if (type == "double")
        p.values = std::vector<double>();
      else if (type == "int")
        p.values = std::vector<int32_t>();
      else if (type == "uchar")
        p.values = std::vector<uint8_t>();
      else
        return fail("unsupported property type '" + type + "'");
      ply.elements.back().properties.push_back(std::move(p));
    } else {
      return fail("unexpected header line '" + line + "'");
    }
  }
  if (line != "end_header")
    return fail("PLY header has no end");

  // What the header claims is checked against what the file holds before anything is
  // allocated for it: a count no file of this size can carry is a damaged file.
  const std::streamoff bodyStart = in.tellg();
  in.seekg(0, std::ios::end);
  int64_t bodyLeft = int64_t(in.tellg() - bodyStart);
  in.seekg(bodyStart);
  if (!in)
    return fail("cannot read");
  for (PlyElement& e : ply.elements) {
    const bool list = layouts[size_t(&e - ply.elements.data())].list;
    int64_t rowBytes = list ? 1 + 3 * int64_t(sizeof(int32_t)) : 0;
    for (const PlyProperty& p : e.properties)
      rowBytes += std::visit([](const auto& v) { return int64_t(sizeof v[0]); }, p.values);
    if (rowBytes == 0)
      continue; // rows without properties hold nothing to read
    if (e.count > bodyLeft / rowBytes)
      return fail("PLY file is truncated");
    bodyLeft -= e.count * rowBytes;
    for (PlyProperty& p : e.properties)
      std::visit([&](auto& v) { v.resize(size_t(e.count)); }, p.values);
    if (list)
      e.triangles.resize(size_t(e.count));
    for (int64_t r = 0; r < e.count; ++r) {
      for (PlyProperty& p : e.properties)
        std::visit([&](auto& v) { in.read(reinterpret_cast<char*>(&v[size_t(r)]), sizeof v[0]); },
                   p.values);
      if (list) {
        unsigned char n = 0;
        in.read(reinterpret_cast<char*>(&n), 1);
        if (n != 3)
          return fail("face is not a triangle");
        in.read(reinterpret_cast<char*>(e.triangles[size_t(r)].data()), 3 * sizeof(int32_t));
      }
      if (!in)
        return fail("PLY file is truncated");
    }
  }
  return ply;
}

std::vector<double> plyColumnAsDouble(const PlyElement& element, const std::string& property,
                                      const std::string& file) {
  for (const PlyProperty& p : element.properties)
    if (p.name == property)
      return std::visit([](const auto& v) { return std::vector<double>(v.begin(), v.end()); },
                        p.values);
  throw Error("PLY element '" + element.name + "' has no property '" + property + "'", file);
}

} // namespace accrete::core
