#include "shapes.h"

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>

namespace accrete::test {

namespace {

constexpr double kPi = std::numbers::pi;

int32_t addVertex(TriangleMesh& m, const Eigen::Vector3d& p) {
  m.vertices.push_back(p);
  return static_cast<int32_t>(m.vertices.size() - 1);
}

std::ofstream openOut(const std::filesystem::path& path, bool binary = false) {
  std::ofstream out(path, binary ? std::ios::binary : std::ios::out);
  if (!out)
    throw std::runtime_error("cannot write " + path.string());
  out.precision(17);
  return out;
}

} // namespace

TriangleMesh makeBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                            i & 4 ? hi.z() : lo.z());
  // Two triangles per face, counter-clockwise seen from outside.
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

TriangleMesh makeDrilledBlock(int k, double solid, double hole, int holesPerAxis, uint32_t seed) {
  const int n = 2 * k + 1;
  std::vector<double> edge{0.0};
  for (int i = 0; i < n; ++i)
    edge.push_back(edge.back() + (i % 2 == 0 ? solid : hole));
  // The channels along each axis, by the odd cells they pass through across it.
  std::mt19937 random(seed);
  std::array<std::vector<uint8_t>, 3> drilled;
  for (auto& axis : drilled) {
    std::vector<int> rows;
    for (int a = 1; a < n; a += 2)
      for (int b = 1; b < n; b += 2)
        rows.push_back(a * n + b);
    axis.assign(size_t(n * n), 0);
    for (int i = 0; i < holesPerAxis && i < int(rows.size()); ++i) {
      std::swap(rows[size_t(i)], rows[size_t(i) + random() % (rows.size() - size_t(i))]);
      axis[size_t(rows[size_t(i)])] = 1;
    }
  }
  auto empty = [&](int i, int j, int l) {
    if (i < 0 || j < 0 || l < 0 || i >= n || j >= n || l >= n)
      return true;
    return drilled[0][size_t(j * n + l)] || drilled[1][size_t(i * n + l)] ||
           drilled[2][size_t(i * n + j)];
  };
  TriangleMesh m;
  std::map<std::array<int, 3>, int32_t> corner;
  auto vertex = [&](const std::array<int, 3>& c) {
    const auto [it, added] = corner.try_emplace(c, int32_t(m.vertices.size()));
    if (added)
      m.vertices.emplace_back(edge[size_t(c[0])], edge[size_t(c[1])], edge[size_t(c[2])]);
    return it->second;
  };
  // Each solid cell's faces towards empty ones, counter-clockwise seen from outside.
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l < n; ++l) {
        if (empty(i, j, l))
          continue;
        for (int axis = 0; axis < 3; ++axis)
          for (int side : {-1, 1}) {
            std::array<int, 3> next{i, j, l};
            next[size_t(axis)] += side;
            if (!empty(next[0], next[1], next[2]))
              continue;
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            std::array<int, 3> base{i, j, l};
            base[size_t(axis)] += side > 0;
            std::array<int32_t, 4> q;
            for (int c = 0; c < 4; ++c) {
              std::array<int, 3> p = base;
              p[size_t(u)] += c == 1 || c == 2;
              p[size_t(v)] += c >= 2;
              q[size_t(c)] = vertex(p);
            }
            if (side < 0)
              std::swap(q[1], q[3]);
            m.triangles.push_back({q[0], q[1], q[2]});
            m.triangles.push_back({q[0], q[2], q[3]});
          }
      }
  return m;
}

TriangleMesh makeSphere(const Eigen::Vector3d& centre, double radius, int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  for (const auto& p : std::vector<Eigen::Vector3d>{{-1, t, 0},
                                                    {1, t, 0},
                                                    {-1, -t, 0},
                                                    {1, -t, 0},
                                                    {0, -1, t},
                                                    {0, 1, t},
                                                    {0, -1, -t},
                                                    {0, 1, -t},
                                                    {t, 0, -1},
                                                    {t, 0, 1},
                                                    {-t, 0, -1},
                                                    {-t, 0, 1}})
    m.vertices.push_back(p.normalized());
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int32_t, int32_t>, int32_t> midpoints;
    auto midpoint = [&](int32_t a, int32_t b) {
      const auto key = std::minmax(a, b);
      auto it = midpoints.find(key);
      if (it != midpoints.end())
        return it->second;
      const int32_t id = addVertex(m, (m.vertices[a] + m.vertices[b]).normalized());
      midpoints.emplace(key, id);
      return id;
    };
    std::vector<std::array<int32_t, 3>> next;
    for (const auto& f : m.triangles) {
      const int32_t ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    m.triangles = std::move(next);
  }
  for (Eigen::Vector3d& v : m.vertices)
    v = centre + radius * v;
  return m;
}

TriangleMesh makeTorus(const Eigen::Vector3d& centre, double majorRadius, double minorRadius,
                       int majorSegments, int minorSegments) {
  TriangleMesh m;
  for (int i = 0; i < majorSegments; ++i)
    for (int j = 0; j < minorSegments; ++j) {
      const double u = 2.0 * kPi * i / majorSegments, v = 2.0 * kPi * j / minorSegments;
      const double r = majorRadius + minorRadius * std::cos(v);
      m.vertices.push_back(
          centre + Eigen::Vector3d(r * std::cos(u), r * std::sin(u), minorRadius * std::sin(v)));
    }
  auto id = [&](int i, int j) {
    return static_cast<int32_t>((i % majorSegments) * minorSegments + (j % minorSegments));
  };
  for (int i = 0; i < majorSegments; ++i)
    for (int j = 0; j < minorSegments; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

TriangleMesh makePolarPatch(double innerRadius, double outerRadius, int rings, int segments,
                            const std::function<Eigen::Vector3d(double, double)>& place) {
  TriangleMesh m;
  const bool disk = innerRadius <= 0.0;
  const int first = disk ? 1 : 0;
  if (disk)
    m.vertices.push_back(place(0.0, 0.0));
  for (int i = first; i <= rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double r = innerRadius + (outerRadius - innerRadius) * i / rings;
      m.vertices.push_back(place(r, 2.0 * kPi * j / segments));
    }
  auto id = [&](int i, int j) {
    return static_cast<int32_t>((disk ? 1 : 0) + (i - first) * segments + (j % segments));
  };
  if (disk)
    for (int j = 0; j < segments; ++j)
      m.triangles.push_back({0, id(1, j), id(1, j + 1)});
  for (int i = first; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

TriangleMesh makeDisk(double radius, int rings, int segments) {
  return makePolarPatch(0.0, radius, rings, segments, [](double r, double phi) {
    return Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), 0.0);
  });
}

TriangleMesh makeAnnulus(double innerRadius, double outerRadius, int rings, int segments) {
  return makePolarPatch(innerRadius, outerRadius, rings, segments, [](double r, double phi) {
    return Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), 0.0);
  });
}

TriangleMesh makeSphericalCap(double radius, double polarAngle, int rings, int segments) {
  // r is the geodesic distance from the pole.
  return makePolarPatch(0.0, radius * polarAngle, rings, segments, [=](double r, double phi) {
    const double theta = r / radius;
    return Eigen::Vector3d(radius * std::sin(theta) * std::cos(phi),
                           radius * std::sin(theta) * std::sin(phi), radius * std::cos(theta));
  });
}

TriangleMesh makeTube(const std::function<Eigen::Vector3d(double)>& curve,
                      const std::function<double(double)>& radius, int lengthSegments, int sides) {
  TriangleMesh m;
  // Rotation-minimising frames by the double reflection method (Wang et al. 2008).
  std::vector<Eigen::Vector3d> points, tangents, normals;
  for (int i = 0; i <= lengthSegments; ++i) {
    const double s = double(i) / lengthSegments, h = 1e-5;
    points.push_back(curve(s));
    tangents.push_back((curve(std::min(1.0, s + h)) - curve(std::max(0.0, s - h))).normalized());
  }
  Eigen::Vector3d n0 = tangents[0].unitOrthogonal();
  normals.push_back(n0);
  for (int i = 0; i < lengthSegments; ++i) {
    const Eigen::Vector3d v1 = points[i + 1] - points[i];
    const double c1 = v1.squaredNorm();
    const Eigen::Vector3d rL = normals[i] - (2.0 / c1) * v1.dot(normals[i]) * v1;
    const Eigen::Vector3d tL = tangents[i] - (2.0 / c1) * v1.dot(tangents[i]) * v1;
    const Eigen::Vector3d v2 = tangents[i + 1] - tL;
    const double c2 = v2.squaredNorm();
    normals.push_back(c2 > 0 ? Eigen::Vector3d(rL - (2.0 / c2) * v2.dot(rL) * v2) : rL);
  }
  auto ring = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& t, const Eigen::Vector3d& n,
                  double r) {
    const Eigen::Vector3d b = t.cross(n);
    const int32_t first = static_cast<int32_t>(m.vertices.size());
    for (int k = 0; k < sides; ++k) {
      const double a = 2.0 * kPi * k / sides;
      m.vertices.push_back(p + r * (std::cos(a) * n + std::sin(a) * b));
    }
    return first;
  };
  auto stitch = [&](int32_t a, int32_t b) { // ring a to ring b, outward
    for (int k = 0; k < sides; ++k) {
      const int32_t a0 = a + k, a1 = a + (k + 1) % sides, b0 = b + k, b1 = b + (k + 1) % sides;
      m.triangles.push_back({a0, a1, b1});
      m.triangles.push_back({a0, b1, b0});
    }
  };
  std::vector<int32_t> rings;
  for (int i = 0; i <= lengthSegments; ++i)
    rings.push_back(ring(points[i], tangents[i], normals[i], radius(double(i) / lengthSegments)));
  for (int i = 0; i < lengthSegments; ++i)
    stitch(rings[i], rings[i + 1]);
  // Flat disc at the start, its normal against the tangent.
  const int32_t start = addVertex(m, points.front());
  for (int k = 0; k < sides; ++k)
    m.triangles.push_back({start, rings.front() + (k + 1) % sides, rings.front() + k});
  // Hemisphere at the end.
  const double rEnd = radius(1.0);
  int32_t previous = rings.back();
  const int capRings = std::max(2, sides / 4);
  for (int q = 1; q < capRings; ++q) {
    const double phi = 0.5 * kPi * q / capRings;
    const int32_t r = ring(points.back() + rEnd * std::sin(phi) * tangents.back(), tangents.back(),
                           normals.back(), rEnd * std::cos(phi));
    stitch(previous, r);
    previous = r;
  }
  const int32_t tip = addVertex(m, points.back() + rEnd * tangents.back());
  for (int k = 0; k < sides; ++k)
    m.triangles.push_back({previous + k, previous + (k + 1) % sides, tip});
  return m;
}

TriangleMesh makeCrook(double column, double bend, double drop,
                       const std::function<double(double)>& radius, int lengthSegments, int sides) {
  const double arc = kPi * bend, length = column + arc + drop;
  auto curve = [=](double s) -> Eigen::Vector3d {
    const double d = s * length;
    if (d <= column)
      return {0.0, 0.0, d};
    if (d <= column + arc) {
      const double a = kPi - (d - column) / bend;
      return {bend + bend * std::cos(a), 0.0, column + bend * std::sin(a)};
    }
    return {2.0 * bend, 0.0, column - (d - column - arc)};
  };
  return makeTube(
      curve, [=](double s) { return radius(s * length); }, lengthSegments, sides);
}

TriangleMesh makeHook() {
  // Column 30 mm, an arc of radius 12 mm over the top, then 14 mm hanging straight down; the
  // tube is 4.5 mm in radius and flares to 8 mm at the foot so that the part stands firmly.
  constexpr double r = 4.5;
  return makeCrook(
      30.0, 12.0, 14.0, [](double d) { return r + 3.5 * std::exp(-d / 3.0); }, 120, 32);
}

TriangleMesh placedOnPlatform(TriangleMesh m) {
  const Eigen::AlignedBox3d b = m.bounds();
  const Eigen::Vector3d shift(-b.center().x(), -b.center().y(), -b.min().z());
  for (Eigen::Vector3d& v : m.vertices)
    v += shift;
  return m;
}

TriangleMesh merge(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m = a;
  const int32_t offset = static_cast<int32_t>(a.vertices.size());
  m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto f : b.triangles)
    m.triangles.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  return m;
}

TriangleMesh flipped(TriangleMesh mesh) {
  for (auto& f : mesh.triangles)
    std::swap(f[1], f[2]);
  return mesh;
}

void writeStlBinary(const TriangleMesh& mesh, const std::filesystem::path& path) {
  std::ofstream out = openOut(path, true);
  char header[80] = "binary STL written by the accrete tests";
  out.write(header, 80);
  const uint32_t n = static_cast<uint32_t>(mesh.triangles.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (int32_t t = 0; t < int32_t(n); ++t) {
    const Eigen::Vector3f normal = mesh.areaNormal(t).normalized().cast<float>();
    out.write(reinterpret_cast<const char*>(normal.data()), 12);
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3f p = mesh.vertices[mesh.triangles[t][c]].cast<float>();
      out.write(reinterpret_cast<const char*>(p.data()), 12);
    }
    const uint16_t attributes = 0;
    out.write(reinterpret_cast<const char*>(&attributes), 2);
  }
}

void writeStlAscii(const TriangleMesh& mesh, const std::filesystem::path& path) {
  std::ofstream out = openOut(path);
  out << "solid test\n";
  for (int32_t t = 0; t < int32_t(mesh.triangles.size()); ++t) {
    const Eigen::Vector3d n = mesh.areaNormal(t).normalized();
    out << "  facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n    outer loop\n";
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d& p = mesh.vertices[mesh.triangles[t][c]];
      out << "      vertex " << float(p.x()) << " " << float(p.y()) << " " << float(p.z()) << "\n";
    }
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid test\n";
}

void writeObj(const TriangleMesh& mesh, const std::filesystem::path& path) {
  std::ofstream out = openOut(path);
  out << "# test mesh\no part\n";
  for (const Eigen::Vector3d& v : mesh.vertices)
    out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& f : mesh.triangles)
    out << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
}

void writeOff(const TriangleMesh& mesh, const std::filesystem::path& path) {
  std::ofstream out = openOut(path);
  out << "OFF\n" << mesh.vertices.size() << " " << mesh.triangles.size() << " 0\n";
  for (const Eigen::Vector3d& v : mesh.vertices)
    out << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& f : mesh.triangles)
    out << "3 " << f[0] << " " << f[1] << " " << f[2] << "\n";
}

void writePlyAscii(const TriangleMesh& mesh, const std::filesystem::path& path) {
  std::ofstream out = openOut(path);
  out << "ply\nformat ascii 1.0\nelement vertex " << mesh.vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
      << mesh.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Eigen::Vector3d& v : mesh.vertices)
    out << float(v.x()) << " " << float(v.y()) << " " << float(v.z()) << "\n";
  for (const auto& f : mesh.triangles)
    out << "3 " << f[0] << " " << f[1] << " " << f[2] << "\n";
}

namespace {

uint32_t crc32(const std::string& data) {
  uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char c : data) {
    crc ^= c;
    for (int k = 0; k < 8; ++k)
      crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

template <class T>
void put(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

// A ZIP archive with stored (uncompressed) entries.
std::string zipStored(const std::vector<std::pair<std::string, std::string>>& entries) {
  std::string body, directory;
  for (const auto& [name, data] : entries) {
    const uint32_t offset = static_cast<uint32_t>(body.size());
    const uint32_t crc = crc32(data), size = static_cast<uint32_t>(data.size());
    put<uint32_t>(body, 0x04034b50);
    put<uint16_t>(body, 20);
    put<uint16_t>(body, 0);
    put<uint16_t>(body, 0); // stored
    put<uint16_t>(body, 0);
    put<uint16_t>(body, 0x21);
    put<uint32_t>(body, crc);
    put<uint32_t>(body, size);
    put<uint32_t>(body, size);
    put<uint16_t>(body, static_cast<uint16_t>(name.size()));
    put<uint16_t>(body, 0);
    body += name;
    body += data;
    put<uint32_t>(directory, 0x02014b50);
    put<uint16_t>(directory, 20);
    put<uint16_t>(directory, 20);
    put<uint16_t>(directory, 0);
    put<uint16_t>(directory, 0);
    put<uint16_t>(directory, 0);
    put<uint16_t>(directory, 0x21);
    put<uint32_t>(directory, crc);
    put<uint32_t>(directory, size);
    put<uint32_t>(directory, size);
    put<uint16_t>(directory, static_cast<uint16_t>(name.size()));
    put<uint16_t>(directory, 0);
    put<uint16_t>(directory, 0);
    put<uint16_t>(directory, 0);
    put<uint16_t>(directory, 0);
    put<uint32_t>(directory, 0);
    put<uint32_t>(directory, offset);
    directory += name;
  }
  std::string zip = body + directory;
  put<uint32_t>(zip, 0x06054b50);
  put<uint16_t>(zip, 0);
  put<uint16_t>(zip, 0);
  put<uint16_t>(zip, static_cast<uint16_t>(entries.size()));
  put<uint16_t>(zip, static_cast<uint16_t>(entries.size()));
  put<uint32_t>(zip, static_cast<uint32_t>(directory.size()));
  put<uint32_t>(zip, static_cast<uint32_t>(body.size()));
  put<uint16_t>(zip, 0);
  return zip;
}

} // namespace

void write3mf(const TriangleMesh& mesh, const std::filesystem::path& path) {
  std::string model =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<model unit=\"millimeter\" xml:lang=\"en-US\" "
      "xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\">\n<resources>\n"
      "<object id=\"1\" type=\"model\">\n<mesh>\n<vertices>\n";
  char line[160];
  for (const Eigen::Vector3d& v : mesh.vertices) {
    std::snprintf(line, sizeof line, "<vertex x=\"%.9g\" y=\"%.9g\" z=\"%.9g\"/>\n", v.x(), v.y(),
                  v.z());
    model += line;
  }
  model += "</vertices>\n<triangles>\n";
  for (const auto& f : mesh.triangles) {
    std::snprintf(line, sizeof line, "<triangle v1=\"%d\" v2=\"%d\" v3=\"%d\"/>\n", f[0], f[1],
                  f[2]);
    model += line;
  }
  model += "</triangles>\n</mesh>\n</object>\n</resources>\n<build>\n<item objectid=\"1\"/>\n"
           "</build>\n</model>\n";
  const std::string types =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Types "
      "xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">\n<Default "
      "Extension=\"rels\" "
      "ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>"
      "\n<Default Extension=\"model\" "
      "ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/>\n</Types>\n";
  const std::string rels =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Relationships "
      "xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\n<Relationship "
      "Target=\"/3D/3dmodel.model\" Id=\"rel0\" "
      "Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/>\n</Relationships>\n";
  std::ofstream out = openOut(path, true);
  out << zipStored(
      {{"[Content_Types].xml", types}, {"_rels/.rels", rels}, {"3D/3dmodel.model", model}});
}

} // namespace accrete::test
