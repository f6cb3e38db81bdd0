#include "accrete/core/working_surfaces.h"

#include "../cgal/trim.h"
#include "accrete/core/errors.h"
#include "accrete/core/geometry.h"
#include "accrete/core/model_cells.h"
#include "accrete/core/resources.h"
#include "accrete/core/triangle_bins.h"
#include "accrete/core/voxel_neighbors.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <unordered_map>

namespace accrete::core {

std::optional<ContourMethod> parseContourMethod(const std::string& name) {
  if (name == "dual")
    return ContourMethod::DualContouring;
  if (name == "tetra")
    return ContourMethod::MarchingTetrahedra;
  return std::nullopt;
}

std::string toString(ContourMethod method) {
  return method == ContourMethod::DualContouring ? "dual" : "tetra";
}

std::optional<LayerCalibration> parseLayerCalibration(const std::string& name) {
  if (name == "measured")
    return LayerCalibration::Measured;
  if (name == "paper")
    return LayerCalibration::Paper;
  return std::nullopt;
}

std::string toString(LayerCalibration calibration) {
  return calibration == LayerCalibration::Measured ? "measured" : "paper";
}

FieldRate measureFieldRate(const VoxelGrid& grid, const GrowingField& growing, double maxJump) {
  // Per voxel with six grown face neighbours: its gradient (G per voxel) and its largest
  // difference to one of them.
  std::vector<std::pair<double, double>> measured; // (|grad G| in G per voxel, largest jump)
  for (int32_t v = 0; v < int32_t(grid.size()); ++v) {
    const int32_t g = growing.layer[size_t(v)];
    if (g <= 0)
      continue;
    const Eigen::Vector3i& c = grid.voxels[v];
    Eigen::Vector3d gradient;
    double jump = 0.0;
    bool complete = true;
    for (int a = 0; a < 3 && complete; ++a) {
      Eigen::Vector3i lo = c, hi = c;
      --lo[a];
      ++hi[a];
      const int32_t l = grid.voxelAt(lo), h = grid.voxelAt(hi);
      if (l < 0 || h < 0 || growing.layer[size_t(l)] <= 0 || growing.layer[size_t(h)] <= 0) {
        complete = false;
        break;
      }
      const int32_t gl = growing.layer[size_t(l)], gh = growing.layer[size_t(h)];
      gradient[a] = 0.5 * double(gh - gl);
      jump = std::max({jump, double(std::abs(gh - g)), double(std::abs(g - gl))});
    }
    if (complete)
      measured.emplace_back(gradient.norm(), jump);
  }
  FieldRate rate;
  if (measured.empty()) {
    rate.perMm = 1.0 / (1.25 * grid.width); // too thin to measure: the paper's calibration
    return rate;
  }
  std::vector<double> lengths(measured.size());
  for (size_t n = 0; n < measured.size(); ++n)
    lengths[n] = measured[n].first;
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  rate.perVoxel = std::max(1.0, lengths[lengths.size() / 2]);
  double sum = 0.0;
  for (const auto& [length, jump] : measured)
    if (jump <= maxJump * rate.perVoxel) {
      sum += length;
      ++rate.samples;
    }
  rate.perMm = rate.samples > 0 && sum > 0.0 ? sum / double(rate.samples) / grid.width
                                             : 1.0 / (1.25 * grid.width);
  return rate;
}

double isovalueOf(int32_t i, double step) {
  double g = 0.5 + (double(i) - 0.5) * step;
  // A sample of G is an integer; an isovalue on one would put vertices on samples.
  if (std::abs(g - std::round(g)) < 1e-6)
    g -= 1e-3;
  return g;
}

namespace {

constexpr float kUndefined = std::numeric_limits<float>::quiet_NaN();

struct PositionHash {
  size_t operator()(const Eigen::Vector3d& p) const {
    return std::hash<double>()(p.x()) ^ (std::hash<double>()(p.y()) * 31) ^
           (std::hash<double>()(p.z()) * 1009);
  }
};
struct PositionEqual {
  bool operator()(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    return a.x() == b.x() && a.y() == b.y() && a.z() == b.z();
  }
};

} // namespace

double SampledField::interpolate(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d u = (p - origin) / width;
  Eigen::Vector3i base;
  Eigen::Vector3d t;
  for (int a = 0; a < 3; ++a) {
    base[a] = std::clamp(int(std::floor(u[a])), 0, dims[a] - 2);
    t[a] = std::clamp(u[a] - base[a], 0.0, 1.0);
  }
  double value = 0.0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3i s = base + Eigen::Vector3i(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    const double weight =
        (c & 1 ? t.x() : 1 - t.x()) * (c & 2 ? t.y() : 1 - t.y()) * (c & 4 ? t.z() : 1 - t.z());
    value += weight * at(s);
  }
  return value;
}

SampledField sampleGrowingField(const VoxelGrid& grid, const GrowingField& growing,
                                int relaxIterations) {
  // Padding: three samples on each side in x and y, one below the platform and three above.
  const Eigen::Vector3i pad(3, 3, 1);
  SampledField f;
  f.dims = grid.dims + Eigen::Vector3i(6, 6, 4);
  f.width = grid.width;
  f.origin = grid.cellCenter(-pad);
  f.values.assign(size_t(f.dims.prod()), kUndefined);
  std::vector<uint8_t> blocked(f.values.size(), 0); // missed voxels stay undefined
  auto index = [&](int i, int j, int k) {
    return size_t(i) + size_t(f.dims.x()) * (size_t(j) + size_t(f.dims.y()) * size_t(k));
  };
  for (int32_t v = 0; v < int32_t(grid.size()); ++v) {
    const Eigen::Vector3i s = grid.voxels[v] + pad;
    const int32_t g = growing.layer[size_t(v)];
    if (g > 0)
      f.values[index(s.x(), s.y(), s.z())] = float(g);
    else
      blocked[index(s.x(), s.y(), s.z())] = 1;
  }
  // Below the platform G = 0: the first layers' surfaces then meet the plate.
  for (int j = 0; j < f.dims.y(); ++j)
    for (int i = 0; i < f.dims.x(); ++i)
      f.values[index(i, j, 0)] = 0.0f;

  // Three rings of extension past the voxels: each new sample is the mean, over its defined
  // neighbours (all 26) from the ring before, of the neighbour's value carried along its
  // gradient. This continues G as it is, a linear G exactly (flat layers stay flat to the
  // wall), and in every direction, so that the isosurfaces leave H~ also at a grazing angle and
  // reach past the model's surface to be trimmed there.
  auto gradientAt = [&](int i, int j, int k) {
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    const int s[3] = {i, j, k};
    for (int a = 0; a < 3; ++a) {
      int lo[3] = {i, j, k}, hi[3] = {i, j, k};
      lo[a] = std::max(a == 2 ? 1 : 0, s[a] - 1);
      hi[a] = std::min(f.dims[a] - 1, s[a] + 1);
      if (std::isnan(f.values[index(lo[0], lo[1], lo[2])]))
        lo[a] = s[a];
      if (std::isnan(f.values[index(hi[0], hi[1], hi[2])]))
        hi[a] = s[a];
      if (hi[a] != lo[a])
        g[a] = (f.values[index(hi[0], hi[1], hi[2])] - f.values[index(lo[0], lo[1], lo[2])]) /
               double(hi[a] - lo[a]);
    }
    return g; // per sample step
  };
  for (int ring = 0; ring < 3; ++ring) {
    std::vector<float> next = f.values;
    tbb::parallel_for(
        tbb::blocked_range<int>(1, f.dims.z()), [&](const tbb::blocked_range<int>& r) {
          for (int k = r.begin(); k != r.end(); ++k)
            for (int j = 0; j < f.dims.y(); ++j)
              for (int i = 0; i < f.dims.x(); ++i) {
                const size_t c = index(i, j, k);
                if (!std::isnan(f.values[c]) || blocked[c])
                  continue;
                double sum = 0.0;
                int count = 0;
                for (int dz = -1; dz <= 1; ++dz)
                  for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                      const int x = i + dx, y = j + dy, z = k + dz;
                      if (x < 0 || y < 0 || z < 1 || x >= f.dims.x() || y >= f.dims.y() ||
                          z >= f.dims.z())
                        continue; // the platform row does not spread upwards
                      const float value = f.values[index(x, y, z)];
                      if (std::isnan(value))
                        continue;
                      sum += value - gradientAt(x, y, z).dot(Eigen::Vector3d(dx, dy, dz));
                      ++count;
                    }
                if (count > 0)
                  next[c] = float(sum / count);
              }
        });
    f.values = std::move(next);
  }
  f.layers = f.values;
  relaxWithinLayers(f, relaxIterations);
  return f;
}

void relaxWithinLayers(SampledField& f, int iterations, float band) {
  if (f.layers.size() != f.values.size())
    f.layers = f.values;
  const Eigen::Vector3i d = f.dims;
  const size_t sx = 1, sy = size_t(d.x()), sz = size_t(d.x()) * size_t(d.y());
  // Over-relaxation speeds the long wavelengths (a gently tilted front's wide terraces) up;
  // below 2 it converges.
  constexpr float kOmega = 1.8f;
  for (int sweep = 0; sweep < iterations; ++sweep)
    for (int colour = 0; colour < 2; ++colour)
      tbb::parallel_for(tbb::blocked_range<int>(1, d.z()), [&](const tbb::blocked_range<int>& r) {
        for (int k = r.begin(); k != r.end(); ++k)
          for (int j = 0; j < d.y(); ++j)
            for (int i = (j + k + colour) & 1; i < d.x(); i += 2) {
              const size_t c = size_t(i) * sx + size_t(j) * sy + size_t(k) * sz;
              const float value = f.values[c];
              if (std::isnan(value))
                continue;
              // Second differences along the axes with both neighbours defined; where one is
              // missing (the field's edge, a missed voxel) G is continued linearly, which adds
              // no curvature, so a linear G is a fixed point up to its edges.
              float curvature = 0.0f;
              int axes = 0;
              const int at[3] = {i, j, k};
              const size_t stride[3] = {sx, sy, sz};
              for (int a = 0; a < 3; ++a) {
                if (at[a] == 0 || at[a] + 1 >= d[a])
                  continue;
                const float lo = f.values[c - stride[a]], hi = f.values[c + stride[a]];
                if (std::isnan(lo) || std::isnan(hi))
                  continue;
                curvature += lo + hi - 2.0f * value;
                ++axes;
              }
              if (axes == 0)
                continue;
              const float layer = f.layers[c];
              f.values[c] = std::clamp(value + kOmega * curvature / float(2 * axes), layer - band,
                                       layer + band);
            }
      });
}

namespace {

// Corner c of a cell is at offset (c & 1, c >> 1 & 1, c >> 2 & 1); the 12 cube edges.
constexpr int kCubeEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                   {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

// Sheets of a cell by its corners above the isovalue (bit c set): each group of above corners
// joined by cube edges is one sheet, and all corners below are one region. Neighbouring cells
// agree on every face this way (two above corners across a face diagonal stay apart), so the
// surface is a manifold wherever each sheet gets its own vertex (dual contouring's ambiguous
// cells made manifold). component[config][corner] is the sheet of an above corner, or -1.
struct SheetTable {
  std::array<std::array<int8_t, 8>, 256> component{};
  std::array<int8_t, 256> count{};
  SheetTable() {
    for (int config = 0; config < 256; ++config) {
      std::array<int8_t, 8> label;
      label.fill(-1);
      int8_t next = 0;
      for (int start = 0; start < 8; ++start) {
        if (!(config >> start & 1) || label[start] >= 0)
          continue;
        std::array<int, 8> stack{};
        int top = 0;
        stack[top++] = start;
        label[start] = next;
        while (top > 0) {
          const int c = stack[--top];
          for (const auto& e : kCubeEdges) {
            const int other = e[0] == c ? e[1] : e[1] == c ? e[0] : -1;
            if (other >= 0 && (config >> other & 1) && label[other] < 0) {
              label[other] = next;
              stack[top++] = other;
            }
          }
        }
        ++next;
      }
      component[config] = label;
      count[config] = next;
    }
  }
};

const SheetTable& sheets() {
  static const SheetTable table;
  return table;
}

class Contourer {
public:
  // maxJump: the largest difference of G across a sample edge that a surface may cross. Where
  // the governed growth stalled, neighbouring voxels differ by many layers and all the
  // surfaces in between would pass between them, with no material of theirs there.
  // `only`: the samples (linear indices, ascending) whose edges may cross the isovalue; the
  // others are not visited (null: all of them).
  Contourer(const SampledField& field, double isovalue, double maxJump,
            const std::vector<uint32_t>* only = nullptr)
      : f_(field), g_(isovalue), maxJump_(maxJump), only_(only) {}

  bool above(const Eigen::Vector3i& s) const { return f_.at(s) >= g_; }
  bool defined(const Eigen::Vector3i& s) const { return !std::isnan(f_.at(s)); }
  Eigen::Vector3d position(const Eigen::Vector3i& s) const {
    return f_.origin + f_.width * s.cast<double>();
  }

  // Central differences where both neighbours are defined, one-sided otherwise.
  Eigen::Vector3d gradient(const Eigen::Vector3i& s) const {
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3i lo = s, hi = s;
      lo[a] = std::max(0, s[a] - 1);
      hi[a] = std::min(f_.dims[a] - 1, s[a] + 1);
      if (!defined(lo))
        lo = s;
      if (!defined(hi))
        hi = s;
      if (hi[a] != lo[a])
        g[a] = (f_.at(hi) - f_.at(lo)) / (f_.width * (hi[a] - lo[a]));
    }
    return g;
  }

  // The crossing on the segment a-b (one end above, one below) and the field's normal there.
  void crossing(const Eigen::Vector3i& a, const Eigen::Vector3i& b, Eigen::Vector3d& point,
                Eigen::Vector3d& normal) const {
    const double fa = f_.at(a), fb = f_.at(b);
    const double t = std::clamp((g_ - fa) / (fb - fa), 0.0, 1.0);
    point = position(a) + t * (position(b) - position(a));
    normal = (1 - t) * gradient(a) + t * gradient(b);
    const double length = normal.norm();
    normal = length > 0 ? Eigen::Vector3d(normal / length) : Eigen::Vector3d::Zero();
  }

  TriangleMesh dual() const;
  TriangleMesh tetrahedra() const;

private:
  const SampledField& f_;
  double g_;
  double maxJump_;
  const std::vector<uint32_t>* only_;
};

struct SheetVertex {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  Eigen::Vector3d mass = Eigen::Vector3d::Zero();
  int count = 0;
};

TriangleMesh Contourer::dual() const {
  const Eigen::Vector3i d = f_.dims;
  auto cellIndex = [&](const Eigen::Vector3i& c) {
    return int64_t(c.x()) + int64_t(d.x()) * (int64_t(c.y()) + int64_t(d.y()) * c.z());
  };
  // Sign-changing sample edges, each with the four cells around it. Found in a fixed number
  // of chunks of the samples in parallel, and joined in their order: the same in any schedule.
  struct Edge {
    Eigen::Vector3i a;
    int axis;
    bool increasing; // the field grows from a to a + e_axis
  };
  auto visit = [&](const Eigen::Vector3i& a, std::vector<Edge>& edges,
                   std::vector<int64_t>& cells) {
    if (!defined(a))
      return;
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Vector3i b = a;
      ++b[axis];
      if (b[axis] >= d[axis] || !defined(b) || above(a) == above(b))
        continue;
      if (std::abs(f_.layerAt(b) - f_.layerAt(a)) > maxJump_)
        continue; // consecutive surfaces crowd here: no material of this layer
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      if (a[u] == 0 || a[v] == 0)
        continue; // the cells around it would leave the samples
      edges.push_back({a, axis, above(b)});
      for (int q = 0; q < 4; ++q) {
        Eigen::Vector3i c = a;
        c[u] -= (q == 0 || q == 3) ? 1 : 0;
        c[v] -= (q == 0 || q == 1) ? 1 : 0;
        cells.push_back(cellIndex(c));
      }
    }
  };
  const size_t samples = only_ ? only_->size() : size_t(d.prod());
  constexpr size_t kChunks = 64;
  std::vector<std::vector<Edge>> edgesOf(kChunks);
  std::vector<std::vector<int64_t>> cellsOf(kChunks);
  tbb::parallel_for(size_t(0), kChunks, [&](size_t chunk) {
    for (size_t n = samples * chunk / kChunks; n < samples * (chunk + 1) / kChunks; ++n) {
      const uint32_t s = only_ ? (*only_)[n] : uint32_t(n);
      visit(Eigen::Vector3i(int(s % uint32_t(d.x())), int((s / uint32_t(d.x())) % uint32_t(d.y())),
                            int(s / (uint32_t(d.x()) * uint32_t(d.y())))),
            edgesOf[chunk], cellsOf[chunk]);
    }
  });
  std::vector<Edge> edges;
  std::vector<int64_t> cells;
  for (size_t chunk = 0; chunk < kChunks; ++chunk) {
    edges.insert(edges.end(), edgesOf[chunk].begin(), edgesOf[chunk].end());
    cells.insert(cells.end(), cellsOf[chunk].begin(), cellsOf[chunk].end());
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());

  // One QEF vertex per sheet of each cell, kept inside its cell; numbered in the cells' order.
  auto cornersOf = [&](int64_t id, std::array<Eigen::Vector3i, 8>& corner, int& config) {
    const Eigen::Vector3i c(int(id % d.x()), int((id / d.x()) % d.y()),
                            int(id / (int64_t(d.x()) * d.y())));
    if (c.x() + 1 >= d.x() || c.y() + 1 >= d.y() || c.z() + 1 >= d.z())
      return false;
    config = 0;
    for (int q = 0; q < 8; ++q) {
      corner[q] = c + Eigen::Vector3i(q & 1, (q >> 1) & 1, (q >> 2) & 1);
      if (!defined(corner[q]))
        return false; // next to an undefined sample (a missed voxel): a hole in the layer
      if (above(corner[q]))
        config |= 1 << q;
    }
    return true;
  };
  std::vector<int32_t> firstVertex(cells.size()); // -1: the cell has no vertex
  tbb::parallel_for(size_t(0), cells.size(), [&](size_t n) {
    std::array<Eigen::Vector3i, 8> corner;
    int config = 0;
    firstVertex[n] = cornersOf(cells[n], corner, config) ? sheets().count[config] : -1;
  });
  size_t vertices = 0;
  for (int32_t& first : firstVertex)
    if (first >= 0) {
      const int32_t count = first;
      first = int32_t(vertices);
      vertices += size_t(count);
    }
  TriangleMesh mesh;
  mesh.vertices.resize(vertices);
  tbb::parallel_for(size_t(0), cells.size(), [&](size_t n) {
    if (firstVertex[n] < 0)
      return;
    std::array<Eigen::Vector3i, 8> corner;
    int config = 0;
    cornersOf(cells[n], corner, config);
    const int count = sheets().count[config];
    std::array<SheetVertex, 4> qef;
    for (const auto& e : kCubeEdges) {
      const bool a = config >> e[0] & 1, b = config >> e[1] & 1;
      if (a == b)
        continue;
      Eigen::Vector3d p, normal;
      crossing(corner[e[0]], corner[e[1]], p, normal);
      SheetVertex& s = qef[size_t(sheets().component[config][a ? e[0] : e[1]])];
      s.ata += normal * normal.transpose();
      s.atb += normal * normal.dot(p);
      s.mass += p;
      ++s.count;
    }
    // Kept a little inside it (0.4 um at w = 0.8 mm; the isovalues keep surfaces 1e-3 of a step
    // off the samples): two sheets whose vertices were clamped onto the same face of
    // neighbouring cells would touch there, a self-intersection to corefinement.
    const Eigen::Vector3d inset = Eigen::Vector3d::Constant(5e-4 * f_.width);
    const Eigen::Vector3d lo = position(corner[0]) + inset,
                          hi = position(corner[0] + Eigen::Vector3i::Ones()) - inset;
    for (int s = 0; s < count; ++s) {
      const SheetVertex& q = qef[size_t(s)];
      const Eigen::Vector3d mass = q.mass / std::max(1, q.count);
      // Regularised towards the mass point as strongly as by one more crossing's plane (each
      // adds n n^T with a unit normal). G steps from voxel to voxel, so the Hermite normals
      // scatter around the sheet's: a weak pull lets the solution run to a corner of the cell,
      // and neighbouring vertices clamped to opposite corners fold the surface (0.05 left 1 %
      // of the Bunny's interior edges turning by over 120 degrees, this none). Along the normal
      // the planes still agree and place the vertex; across it the mass point does.
      const double lambda = 1.0;
      const Eigen::Vector3d x =
          (q.ata + lambda * Eigen::Matrix3d::Identity()).ldlt().solve(q.atb + lambda * mass);
      mesh.vertices[size_t(firstVertex[n] + s)] =
          x.allFinite() ? x.cwiseMax(lo).cwiseMin(hi) : mass;
    }
  });

  // A quad across every sign-changing edge, facing the way G grows: two triangles per edge,
  // in the edges' order.
  auto vertexOf = [&](const Eigen::Vector3i& c, const Eigen::Vector3i& aboveSample) -> int32_t {
    const auto it = std::lower_bound(cells.begin(), cells.end(), cellIndex(c));
    if (it == cells.end() || *it != cellIndex(c) || firstVertex[size_t(it - cells.begin())] < 0)
      return -1;
    int config = 0;
    for (int q = 0; q < 8; ++q)
      if (above(c + Eigen::Vector3i(q & 1, (q >> 1) & 1, (q >> 2) & 1)))
        config |= 1 << q;
    const Eigen::Vector3i o = aboveSample - c;
    return firstVertex[size_t(it - cells.begin())] +
           sheets().component[config][o.x() + 2 * o.y() + 4 * o.z()];
  };
  std::vector<std::array<int32_t, 3>> triangles(2 * edges.size(), {-1, -1, -1});
  tbb::parallel_for(size_t(0), edges.size(), [&](size_t n) {
    const Edge& e = edges[n];
    const int u = (e.axis + 1) % 3, v = (e.axis + 2) % 3;
    Eigen::Vector3i b = e.a;
    ++b[e.axis];
    const Eigen::Vector3i aboveSample = e.increasing ? b : e.a;
    std::array<int32_t, 4> quad;
    for (int q = 0; q < 4; ++q) {
      Eigen::Vector3i c = e.a;
      c[u] -= (q == 0 || q == 3) ? 1 : 0;
      c[v] -= (q == 0 || q == 1) ? 1 : 0;
      quad[size_t(q)] = vertexOf(c, aboveSample);
      if (quad[size_t(q)] < 0)
        return;
    }
    // Counter-clockwise around +axis (u x v = axis); reversed when G decreases along it.
    if (!e.increasing)
      std::swap(quad[1], quad[3]);
    // Split along the diagonal that leaves the larger smallest triangle (never a sliver when
    // the other split avoids it; clamped vertices can make a quad's corners collinear).
    auto area = [&](int32_t a, int32_t b, int32_t c) {
      return (mesh.vertices[b] - mesh.vertices[a])
          .cross(mesh.vertices[c] - mesh.vertices[a])
          .norm();
    };
    const double split02 =
        std::min(area(quad[0], quad[1], quad[2]), area(quad[0], quad[2], quad[3]));
    const double split13 =
        std::min(area(quad[0], quad[1], quad[3]), area(quad[1], quad[2], quad[3]));
    if (split02 >= split13) {
      triangles[2 * n] = {quad[0], quad[1], quad[2]};
      triangles[2 * n + 1] = {quad[0], quad[2], quad[3]};
    } else {
      triangles[2 * n] = {quad[0], quad[1], quad[3]};
      triangles[2 * n + 1] = {quad[1], quad[2], quad[3]};
    }
  });
  mesh.triangles.reserve(triangles.size());
  for (const auto& t : triangles)
    if (t[0] >= 0)
      mesh.triangles.push_back(t);
  return mesh;
}

TriangleMesh Contourer::tetrahedra() const {
  // Six tetrahedra around each cell's main diagonal 0-7, the same in every cell, so that
  // neighbouring cells split their shared faces alike and the surface closes up.
  constexpr int kTets[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7},
                               {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};
  const Eigen::Vector3i d = f_.dims;
  TriangleMesh mesh;
  // One vertex per sign-changing sample pair, shared by every tetrahedron on it.
  std::unordered_map<uint64_t, int32_t> vertexOnEdge;
  auto sampleId = [&](const Eigen::Vector3i& s) {
    return uint64_t(s.x()) +
           uint64_t(d.x()) * (uint64_t(s.y()) + uint64_t(d.y()) * uint64_t(s.z()));
  };
  auto vertex = [&](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
    uint64_t ka = sampleId(a), kb = sampleId(b);
    if (ka > kb)
      std::swap(ka, kb);
    const uint64_t key = ka * uint64_t(d.prod()) + kb;
    auto [it, inserted] = vertexOnEdge.try_emplace(key, int32_t(mesh.vertices.size()));
    if (inserted) {
      Eigen::Vector3d p, n;
      crossing(a, b, p, n);
      mesh.vertices.push_back(p);
    }
    return it->second;
  };
  for (int k = 0; k + 1 < d.z(); ++k)
    for (int j = 0; j + 1 < d.y(); ++j)
      for (int i = 0; i + 1 < d.x(); ++i) {
        std::array<Eigen::Vector3i, 8> corner;
        bool complete = true;
        int config = 0;
        for (int q = 0; q < 8; ++q) {
          corner[q] = Eigen::Vector3i(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1));
          complete &= defined(corner[q]);
          if (complete && above(corner[q]))
            config |= 1 << q;
        }
        if (!complete || config == 0 || config == 255)
          continue;
        float lo = f_.layerAt(corner[0]), hi = lo;
        for (const Eigen::Vector3i& q : corner) {
          lo = std::min(lo, f_.layerAt(q));
          hi = std::max(hi, f_.layerAt(q));
        }
        if (hi - lo > maxJump_ * 1.7320508)
          continue; // see maxJump (a cell's diagonal spans up to sqrt 3 edges)
        for (const auto& tet : kTets) {
          std::array<Eigen::Vector3i, 4> p;
          std::array<bool, 4> up;
          int ups = 0;
          for (int q = 0; q < 4; ++q) {
            p[q] = corner[tet[q]];
            up[q] = config >> tet[q] & 1;
            ups += up[q];
          }
          if (ups == 0 || ups == 4)
            continue;
          // The crossings, ordered so that the triangle faces the above side.
          std::vector<int32_t> ring;
          if (ups == 1 || ups == 3) {
            const bool lone = ups == 1; // the lone corner is above
            int solo = 0;
            while (up[solo] != lone)
              ++solo;
            for (int q = 0; q < 4; ++q)
              if (q != solo)
                ring.push_back(vertex(p[solo], p[q]));
          } else {
            int a0 = -1, a1 = -1, b0 = -1, b1 = -1;
            for (int q = 0; q < 4; ++q)
              (up[q] ? (a0 < 0 ? a0 : a1) : (b0 < 0 ? b0 : b1)) = q;
            ring = {vertex(p[a0], p[b0]), vertex(p[a0], p[b1]), vertex(p[a1], p[b1]),
                    vertex(p[a1], p[b0])};
          }
          // Orient by the field's direction: normal from below to above.
          const Eigen::Vector3d& r0 = mesh.vertices[ring[0]];
          Eigen::Vector3d normal = Eigen::Vector3d::Zero();
          for (size_t q = 1; q + 1 < ring.size(); ++q)
            normal += (mesh.vertices[ring[q]] - r0).cross(mesh.vertices[ring[q + 1]] - r0);
          Eigen::Vector3d aboveMean = Eigen::Vector3d::Zero(), belowMean = aboveMean;
          for (int q = 0; q < 4; ++q)
            (up[q] ? aboveMean : belowMean) += position(p[q]);
          const Eigen::Vector3d upward = aboveMean / ups - belowMean / (4 - ups);
          if (normal.dot(upward) < 0)
            std::reverse(ring.begin(), ring.end());
          for (size_t q = 1; q + 1 < ring.size(); ++q)
            mesh.triangles.push_back({ring[0], ring[q], ring[q + 1]});
        }
      }
  return mesh;
}

// Numbers the vertices as the triangles first use them and drops those no triangle uses.
void numberVerticesByUse(TriangleMesh& mesh) {
  std::vector<int32_t> index(mesh.vertices.size(), -1);
  std::vector<Eigen::Vector3d> vertices;
  vertices.reserve(mesh.vertices.size());
  for (auto& t : mesh.triangles)
    for (int32_t& v : t) {
      if (index[size_t(v)] < 0) {
        index[size_t(v)] = int32_t(vertices.size());
        vertices.push_back(mesh.vertices[size_t(v)]);
      }
      v = index[size_t(v)];
    }
  mesh.vertices = std::move(vertices);
}

// Puts a trimmed surface's triangles and vertices in an order of their own: each triangle
// starts at its least vertex (by coordinates, keeping its orientation), the triangles are sorted
// by their corners, and the vertices are numbered as the triangles first use them. CGAL's
// corefinement returns the same triangles in an order that follows the addresses of its boxes
// (ID_FROM_BOX_ADDRESS), i.e. the heap's layout; regions, the thickness samples and the
// tool-paths follow this order, and the same input must give the same files in any process.
// `flags` holds one value per triangle and follows it.
void canonicalOrder(TriangleMesh& mesh, std::vector<uint8_t>& flag) {
  // The points corefinement constructs where a surface crosses the model differ in their last
  // bits with the order it meets the two edges in, which follows the heap's layout too: on a
  // lattice of 2^-30 mm (about a nanometre) they are the same in every process. Which of the
  // copies of a point a triangle refers to follows that order as well: the copies are made one
  // and the pinched vertices split again below, in an order of the mesh's own.
  std::unordered_map<Eigen::Vector3d, int32_t, PositionHash, PositionEqual> first;
  std::vector<int32_t> weld(mesh.vertices.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    Eigen::Vector3d& p = mesh.vertices[v];
    for (int a = 0; a < 3; ++a)
      p[a] = std::ldexp(std::round(std::ldexp(p[a], 30)), -30) + 0.0; // + 0.0: no -0
    weld[v] = first.try_emplace(p, int32_t(v)).first->second;
  }
  // A triangle's flag rides with it: sorted with it, dropped with it.
  ACCRETE_ASSERT(flag.size() == mesh.triangles.size(), "one flag per triangle");
  std::vector<std::pair<std::array<int32_t, 3>, uint8_t>> flagged;
  flagged.reserve(mesh.triangles.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    std::array<int32_t, 3> c = mesh.triangles[t];
    for (int32_t& v : c)
      v = weld[size_t(v)];
    if (c[0] != c[1] && c[1] != c[2] && c[2] != c[0])
      flagged.emplace_back(c, flag[t]);
  }
  const auto less = [&](int32_t a, int32_t b) {
    const Eigen::Vector3d &p = mesh.vertices[size_t(a)], &q = mesh.vertices[size_t(b)];
    return std::lexicographical_compare(p.data(), p.data() + 3, q.data(), q.data() + 3);
  };
  for (auto& [t, f] : flagged)
    std::rotate(t.begin(), std::min_element(t.begin(), t.end(), less), t.end());
  std::sort(flagged.begin(), flagged.end(), [&](const auto& a, const auto& b) {
    for (int c = 0; c < 3; ++c) {
      if (less(a.first[size_t(c)], b.first[size_t(c)]))
        return true;
      if (less(b.first[size_t(c)], a.first[size_t(c)]))
        return false;
    }
    return a < b; // the same corners twice: a duplicate face
  });
  mesh.triangles.clear();
  flag.clear();
  for (const auto& [t, f] : flagged) {
    mesh.triangles.push_back(t);
    flag.push_back(f);
  }
  numberVerticesByUse(mesh);
  splitPinchedVertices(mesh);
  numberVerticesByUse(mesh);
}

// Every edge of every triangle as (smaller vertex, larger vertex, triangle), sorted: the
// triangles sharing an edge are neighbours in it.
std::vector<std::tuple<int32_t, int32_t, int32_t>> sortedEdges(const TriangleMesh& mesh) {
  std::vector<std::tuple<int32_t, int32_t, int32_t>> edges;
  edges.reserve(3 * mesh.triangles.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int e = 0; e < 3; ++e) {
      const int32_t a = mesh.triangles[t][size_t(e)], b = mesh.triangles[t][size_t((e + 1) % 3)];
      edges.emplace_back(std::min(a, b), std::max(a, b), int32_t(t));
    }
  std::sort(edges.begin(), edges.end());
  return edges;
}

// The edges shared by exactly two triangles: (smaller vertex, larger vertex, triangle, the
// other triangle), in sortedEdges' order. Boundary edges and edges of three or more are left out.
std::vector<std::array<int32_t, 4>> interiorEdges(const TriangleMesh& mesh) {
  const auto edges = sortedEdges(mesh);
  std::vector<std::array<int32_t, 4>> out;
  out.reserve(edges.size() / 2);
  for (size_t i = 0; i < edges.size();) {
    const auto& [a, b, t] = edges[i];
    size_t j = i + 1;
    while (j < edges.size() && std::get<0>(edges[j]) == a && std::get<1>(edges[j]) == b)
      ++j;
    if (j - i == 2)
      out.push_back({a, b, t, std::get<2>(edges[i + 1])});
    i = j;
  }
  return out;
}

// Connected regions of a mesh through shared edges between triangles of the same flag;
// returns the count.
int32_t labelRegions(const TriangleMesh& mesh, std::vector<int32_t>& region,
                     const std::vector<uint8_t>& flags) {
  const size_t n = mesh.triangles.size();
  std::vector<int32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int32_t x) {
    while (parent[size_t(x)] != x)
      x = parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
    return x;
  };
  const auto edges = sortedEdges(mesh);
  for (size_t i = 1; i < edges.size(); ++i)
    if (std::get<0>(edges[i]) == std::get<0>(edges[i - 1]) &&
        std::get<1>(edges[i]) == std::get<1>(edges[i - 1]) &&
        flags[size_t(std::get<2>(edges[i]))] == flags[size_t(std::get<2>(edges[i - 1]))]) {
      const int32_t a = find(std::get<2>(edges[i])), b = find(std::get<2>(edges[i - 1]));
      if (a != b)
        parent[size_t(std::max(a, b))] = std::min(a, b);
    }
  region.assign(n, -1);
  std::vector<int32_t> label(n, -1);
  int32_t count = 0;
  for (size_t t = 0; t < n; ++t) {
    const int32_t root = find(int32_t(t));
    if (label[size_t(root)] < 0)
      label[size_t(root)] = count++;
    region[t] = label[size_t(root)];
  }
  return count;
}

// Welds vertices at (nearly) the same position (dual contouring clamps neighbouring cells'
// vertices onto the same corner), then drops the triangles that collapse or have no area
// (which corefinement refuses) and the vertices no longer used.
void dropDegenerate(TriangleMesh& mesh, double minArea) {
  // Positions within a micrometre-scale snap of each other are one vertex.
  const double snap = std::sqrt(minArea) * 1e3;
  std::unordered_map<Eigen::Vector3d, int32_t, PositionHash, PositionEqual> first;
  std::vector<int32_t> weld(mesh.vertices.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3d key = (mesh.vertices[v] / snap).array().round().matrix();
    weld[v] = first.try_emplace(key, int32_t(v)).first->second;
  }
  std::vector<std::array<int32_t, 3>> kept;
  kept.reserve(mesh.triangles.size());
  for (auto t : mesh.triangles) {
    for (int32_t& c : t)
      c = weld[size_t(c)];
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0])
      continue;
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    if ((mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm() > 2.0 * minArea)
      kept.push_back(t);
  }
  mesh.triangles = std::move(kept);
  numberVerticesByUse(mesh);
}

// Removes the slivers a cut leaves where it grazes a triangle or runs along an edge: triangles
// of (almost) no area (under 2e-6 w^2), flat ones (a height under 1/1000 of the longest edge)
// and specks (no edge over w / 50). The tool-paths' geodesics and a later corefinement cannot
// use them, does_self_intersect counts them as crossing their neighbours, and rounded to the
// lattice a speck can turn over and fold against its neighbour. A needle (one short edge) has
// that edge collapsed (to its midpoint, or to an end where the boundary or a neighbour turning
// over asks for it); a cap (its third corner on its longest edge) has that edge flipped with
// the triangle across it, or is dropped where the edge bounds the surface (its corner moved
// onto the edge). After a few passes, what is left of no area is dropped and the rest kept.
// `flags` follows the triangles. Returns the triangles mended or dropped.
int64_t removeSlivers(TriangleMesh& mesh, std::vector<uint8_t>& flags, double voxelWidth) {
  ACCRETE_ASSERT(flags.size() == mesh.triangles.size(), "one flag per triangle");
  const double minArea = 2e-6 * voxelWidth * voxelWidth, speck = 0.02 * voxelWidth;
  const double shortEdge = std::max(10.0 * std::sqrt(minArea), speck);
  auto& V = mesh.vertices;
  auto& T = mesh.triangles;
  auto doubleArea = [&](const std::array<int32_t, 3>& t) {
    return (V[size_t(t[1])] - V[size_t(t[0])]).cross(V[size_t(t[2])] - V[size_t(t[0])]).norm();
  };
  auto isSliver = [&](const std::array<int32_t, 3>& t) {
    double longest = 0.0;
    for (int e = 0; e < 3; ++e)
      longest = std::max(
          longest, (V[size_t(t[size_t((e + 1) % 3)])] - V[size_t(t[size_t(e)])]).squaredNorm());
    const double area2 = doubleArea(t);
    return area2 <= 2.0 * minArea || area2 <= 2e-3 * longest || longest < speck * speck;
  };
  auto normalOf = [&](const std::array<int32_t, 3>& t) {
    return Eigen::Vector3d(
        (V[size_t(t[1])] - V[size_t(t[0])]).cross(V[size_t(t[2])] - V[size_t(t[0])]));
  };
  int64_t mended = 0;
  for (int pass = 0; pass < 4; ++pass) {
    std::vector<size_t> bad;
    for (size_t t = 0; t < T.size(); ++t)
      if (isSliver(T[t]))
        bad.push_back(t);
    if (bad.empty())
      break;
    const bool last = pass == 3;
    // The mesh as the pass found it, and its triangles around each vertex, ascending:
    // around[start[v] .. start[v + 1]).
    const std::vector<std::array<int32_t, 3>> found = T;
    std::vector<size_t> start(V.size() + 1, 0), around(3 * T.size());
    for (const auto& t : T)
      for (const int32_t v : t)
        ++start[size_t(v) + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    {
      std::vector<size_t> next(start.begin(), start.end() - 1);
      for (size_t t = 0; t < T.size(); ++t)
        for (const int32_t v : T[t])
          around[next[size_t(v)]++] = t;
    }
    auto trianglesAround = [&](int32_t v) {
      return std::make_pair(around.begin() + long(start[size_t(v)]),
                            around.begin() + long(start[size_t(v) + 1]));
    };
    // The first triangle that had the directed edge a -> b.
    auto across = [&](int32_t a, int32_t b) -> std::optional<size_t> {
      for (auto [u, end] = trianglesAround(a); u != end; ++u)
        for (int e = 0; e < 3; ++e)
          if (found[*u][size_t(e)] == a && found[*u][size_t((e + 1) % 3)] == b)
            return *u;
      return std::nullopt;
    };
    // Whether v had an edge of one triangle only.
    auto onBoundary = [&](int32_t v) {
      for (auto [u, end] = trianglesAround(v); u != end; ++u)
        for (int e = 0; e < 3; ++e) {
          const int32_t p = found[*u][size_t(e)], q = found[*u][size_t((e + 1) % 3)];
          if ((p == v || q == v) && !across(q, p))
            return true;
        }
      return false;
    };
    std::vector<uint8_t> touched(V.size(), 0), drop(T.size(), 0);
    std::vector<int32_t> moved(V.size(), -1); // collapsed vertex -> the one it became
    for (const size_t t : bad) {
      const std::array<int32_t, 3> f = T[t];
      if (touched[size_t(f[0])] || touched[size_t(f[1])] || touched[size_t(f[2])])
        continue; // mended next pass, against the mesh as it is then
      ++mended;
      if (last) {
        // Left: only what has no area goes (a speck or a flat triangle stays, a hole of its
        // own would be worse).
        if (doubleArea(f) <= 2.0 * minArea)
          drop[t] = 1;
        continue;
      }
      int shortest = 0, longest = 0;
      double lo = 1e300, hi = -1.0;
      for (int e = 0; e < 3; ++e) {
        const double l = (V[size_t(f[size_t((e + 1) % 3)])] - V[size_t(f[size_t(e)])]).norm();
        if (l < lo)
          lo = l, shortest = e;
        if (l > hi)
          hi = l, longest = e;
      }
      if (lo < shortEdge) {
        // Needle: both ends of the short edge become one vertex, at its midpoint inside the
        // surface, at the boundary's end on the boundary (which lies on the model's surface).
        // A place that turns no triangle around either end over (a thin neighbour would fold
        // back against the surface); none: left for the next pass.
        int32_t a = f[size_t(shortest)], b = f[size_t((shortest + 1) % 3)];
        bool aOn = onBoundary(a), bOn = onBoundary(b);
        if (bOn && !aOn) {
          std::swap(a, b);
          std::swap(aOn, bOn);
        }
        std::vector<Eigen::Vector3d> places;
        if (!aOn)
          places.push_back(0.5 * (V[size_t(a)] + V[size_t(b)]));
        places.push_back(V[size_t(a)]);
        if (aOn == bOn)
          places.push_back(V[size_t(b)]);
        bool collapsed = false;
        for (const Eigen::Vector3d& x : places) {
          bool keepsFacing = true;
          for (const int32_t end : {a, b})
            for (auto [u, uEnd] = trianglesAround(end); u != uEnd; ++u) {
              std::array<int32_t, 3> g = T[*u];
              if (std::count(g.begin(), g.end(), a) + std::count(g.begin(), g.end(), b) > 1)
                continue; // vanishes with the edge
              const Eigen::Vector3d before = normalOf(g);
              const Eigen::Vector3d kept = V[size_t(end)];
              V[size_t(end)] = x;
              const Eigen::Vector3d after = normalOf(g);
              V[size_t(end)] = kept;
              keepsFacing &= after.dot(before) > 0.0;
            }
          if (keepsFacing) {
            V[size_t(a)] = x;
            collapsed = true;
            break;
          }
        }
        if (!collapsed) {
          --mended;
          continue;
        }
        moved[size_t(b)] = a;
        for (const int32_t end : {a, b})
          for (auto [u, uEnd] = trianglesAround(end); u != uEnd; ++u)
            for (const int32_t x : T[*u])
              touched[size_t(x)] = 1;
        continue;
      }
      // Cap: flip its longest edge a-b with the triangle b-a-d across it.
      const int32_t a = f[size_t(longest)], b = f[size_t((longest + 1) % 3)],
                    c = f[size_t((longest + 2) % 3)];
      const std::optional<size_t> other = across(b, a);
      bool flipped = false;
      if (other && !drop[*other] && flags[*other] == flags[t]) {
        const size_t u = *other;
        const std::array<int32_t, 3>& g = T[u];
        int32_t d = -1;
        for (const int32_t x : g)
          if (x != a && x != b)
            d = x;
        const std::array<int32_t, 3> first{a, d, c}, second{d, b, c};
        const Eigen::Vector3d before = normalOf(T[u]);
        if (d >= 0 && !touched[size_t(d)] && !across(c, d) && !across(d, c) && !isSliver(first) &&
            !isSliver(second) && normalOf(first).dot(before) > 0.0 &&
            normalOf(second).dot(before) > 0.0) {
          T[t] = first;
          T[u] = second;
          touched[size_t(a)] = touched[size_t(b)] = touched[size_t(c)] = touched[size_t(d)] = 1;
          flipped = true;
        }
      }
      if (!flipped && !other) {
        // On the boundary: the boundary takes the cap's long edge's place, the corner moved
        // onto that edge (which lies on the model's surface) by the cap's height.
        drop[t] = 1;
        const Eigen::Vector3d ab = V[size_t(b)] - V[size_t(a)];
        const double along =
            std::clamp((V[size_t(c)] - V[size_t(a)]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        V[size_t(c)] = V[size_t(a)] + along * ab;
        touched[size_t(a)] = touched[size_t(b)] = touched[size_t(c)] = 1;
      } else if (!flipped) {
        --mended; // next pass, or dropped on the last
      }
    }
    std::vector<std::array<int32_t, 3>> kept;
    std::vector<uint8_t> keptFlags;
    kept.reserve(T.size());
    for (size_t t = 0; t < T.size(); ++t) {
      if (drop[t])
        continue;
      std::array<int32_t, 3> f = T[t];
      for (int32_t& v : f)
        if (moved[size_t(v)] >= 0)
          v = moved[size_t(v)];
      if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0])
        continue; // the needle and the triangle across its short edge
      kept.push_back(f);
      keptFlags.push_back(flags[t]);
    }
    T = std::move(kept);
    flags = std::move(keptFlags);
  }
  return mended;
}

// A trimmed surface mended for a nozzle to ride, in this order: put in an order of its own (the
// same in every process), slivers of no area mended or dropped, creases cut apart, regions
// crossing themselves dropped. Vertices pinched between two fans are split where slivers were
// dropped, or always with `splitPinched` (a part cut out of a layer may touch itself).
struct Mending {
  int64_t slivers = 0, creases = 0;
  CrossingRemoval crossings;
};
Mending mendSurface(TriangleMesh& mesh, std::vector<uint8_t>& flags, double voxelWidth,
                    bool splitPinched) {
  Mending out;
  canonicalOrder(mesh, flags);
  out.slivers = removeSlivers(mesh, flags, voxelWidth);
  if (splitPinched || out.slivers > 0) {
    splitPinchedVertices(mesh);
    numberVerticesByUse(mesh);
  }
  out.creases = cutAtCreases(mesh, flags);
  out.crossings = removeCrossings(mesh, flags);
  return out;
}

} // namespace

// Gives each fan of triangles around a vertex its own copy of the vertex, so that the surface
// is a manifold at vertices too. Where a surface ends (undefined samples, a crowded gap),
// triangles that belong to different sheets can meet at a single vertex; corefinement
// requires a valid polygon mesh.
void splitPinchedVertices(TriangleMesh& mesh, const std::vector<std::pair<int32_t, int32_t>>* cut) {
  const size_t nv = mesh.vertices.size();
  auto isCut = [&](int32_t a, int32_t b) {
    return cut && std::binary_search(cut->begin(), cut->end(),
                                     std::make_pair(std::min(a, b), std::max(a, b)));
  };
  std::vector<std::vector<std::pair<int32_t, int>>> around(nv); // (triangle, corner)
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c)
      around[size_t(mesh.triangles[t][c])].emplace_back(int32_t(t), c);
  for (size_t v = 0; v < nv; ++v) {
    const auto& fan = around[v];
    if (fan.size() < 2)
      continue;
    // Triangles around v are in one fan when they share an edge at v.
    std::vector<int> label(fan.size(), -1);
    int fans = 0;
    for (size_t start = 0; start < fan.size(); ++start) {
      if (label[start] >= 0)
        continue;
      std::vector<size_t> stack{start};
      label[start] = fans;
      while (!stack.empty()) {
        const size_t a = stack.back();
        stack.pop_back();
        const auto& ta = mesh.triangles[size_t(fan[a].first)];
        for (size_t b = 0; b < fan.size(); ++b) {
          if (label[b] >= 0)
            continue;
          const auto& tb = mesh.triangles[size_t(fan[b].first)];
          bool shares = false;
          for (int i = 0; i < 3 && !shares; ++i)
            for (int j = 0; j < 3 && !shares; ++j)
              shares = ta[i] == tb[j] && ta[i] != int32_t(v) && !isCut(int32_t(v), ta[i]);
          if (shares) {
            label[b] = fans;
            stack.push_back(b);
          }
        }
      }
      ++fans;
    }
    for (int extra = 1; extra < fans; ++extra) {
      const int32_t copy = int32_t(mesh.vertices.size());
      mesh.vertices.push_back(mesh.vertices[v]);
      for (size_t a = 0; a < fan.size(); ++a)
        if (label[a] == extra)
          mesh.triangles[size_t(fan[a].first)][fan[a].second] = copy;
    }
  }
}

int64_t cutAtCreases(TriangleMesh& mesh, std::vector<uint8_t>& flags, double maxTurnDeg) {
  ACCRETE_ASSERT(flags.size() == mesh.triangles.size(), "one flag per triangle");
  const double cosine = std::cos(maxTurnDeg * 3.14159265358979323846 / 180.0);
  // The creases, as (edge, its two triangles).
  auto creasesOf = [&](std::vector<std::pair<int32_t, int32_t>>& creases,
                       std::vector<std::pair<int32_t, int32_t>>& sides) {
    std::vector<Eigen::Vector3d> normal(mesh.triangles.size());
    for (size_t t = 0; t < mesh.triangles.size(); ++t)
      normal[t] = mesh.areaNormal(int32_t(t)).normalized();
    for (const auto& [a, b, t, u] : interiorEdges(mesh))
      if (normal[size_t(t)].dot(normal[size_t(u)]) < cosine) {
        creases.emplace_back(a, b);
        sides.emplace_back(t, u);
      }
  };
  std::vector<std::pair<int32_t, int32_t>> creases, sides;
  creasesOf(creases, sides);
  if (creases.empty())
    return 0;
  splitPinchedVertices(mesh, &creases);
  // A crease that ends inside the surface at both ends (a single folded flap) cannot be cut
  // apart by copying vertices: the smaller of its two triangles, the flap, is dropped.
  std::vector<std::pair<int32_t, int32_t>> left, leftSides;
  creasesOf(left, leftSides);
  if (!left.empty()) {
    std::vector<uint8_t> drop(mesh.triangles.size(), 0);
    for (const auto& [t, u] : leftSides)
      drop[size_t(mesh.areaNormal(t).squaredNorm() <= mesh.areaNormal(u).squaredNorm() ? t : u)] =
          1;
    size_t kept = 0;
    for (size_t t = 0; t < mesh.triangles.size(); ++t)
      if (!drop[t]) {
        mesh.triangles[kept] = mesh.triangles[t];
        flags[kept++] = flags[t];
      }
    mesh.triangles.resize(kept);
    flags.resize(kept);
    splitPinchedVertices(mesh);
    numberVerticesByUse(mesh);
  }
  return int64_t(creases.size());
}

CrossingRemoval removeCrossings(TriangleMesh& mesh, std::vector<uint8_t>& flags) {
  CrossingRemoval out;
  for (int round = 0;; ++round) {
    out.regions = labelRegions(mesh, out.region, flags);
    const std::vector<int32_t> crossing =
        cgal::selfIntersectingTriangles(mesh, out.region, out.regions);
    if (crossing.empty() || round == 3) {
      out.crossing.assign(size_t(out.regions), 0);
      for (int32_t t : crossing)
        out.crossing[size_t(out.region[size_t(t)])] = 1;
      break;
    }
    size_t kept = 0;
    for (size_t t = 0, c = 0; t < mesh.triangles.size(); ++t) {
      if (c < crossing.size() && crossing[c] == int32_t(t)) {
        ++c;
        continue;
      }
      mesh.triangles[kept] = mesh.triangles[t];
      flags[kept++] = flags[t];
    }
    mesh.triangles.resize(kept);
    flags.resize(kept);
    out.removed += int64_t(crossing.size());
    splitPinchedVertices(mesh);
    numberVerticesByUse(mesh);
  }
  return out;
}

std::vector<BoundaryEdge> boundaryEdges(const std::vector<WorkingSurface>& layers) {
  std::vector<BoundaryEdge> out;
  for (const WorkingSurface& s : layers) {
    // Each directed edge once; an edge whose reverse is not there bounds the surface.
    std::vector<std::pair<int32_t, int32_t>> edges;
    edges.reserve(3 * s.mesh.triangles.size());
    for (const auto& t : s.mesh.triangles)
      for (int e = 0; e < 3; ++e)
        edges.emplace_back(t[size_t(e)], t[size_t((e + 1) % 3)]);
    std::vector<std::pair<int32_t, int32_t>> sorted = edges;
    std::sort(sorted.begin(), sorted.end());
    for (const auto& [a, b] : edges)
      if (!std::binary_search(sorted.begin(), sorted.end(), std::make_pair(b, a)))
        out.push_back({s.index, s.mesh.vertices[size_t(a)], s.mesh.vertices[size_t(b)]});
  }
  return out;
}

bool surfacesIntersect(const TriangleMesh& a, const TriangleMesh& b) {
  return cgal::meshesIntersect(a, b);
}

TriangleMesh contourIsosurface(const SampledField& field, double isovalue, ContourMethod method,
                               double maxJump) {
  const Contourer c(field, isovalue, maxJump);
  return method == ContourMethod::DualContouring ? c.dual() : c.tetrahedra();
}

namespace {

// The samples whose edges to their three forward neighbours a surface may cross (the edges
// dual() contours), by the range of G over those edges, in buckets of G `width` wide: the
// isosurface at g is found among the samples of one bucket instead of the whole grid.
class SampleBands {
public:
  SampleBands(const SampledField& f, double maxJump) : width_(std::max(1.0, maxJump)) {
    if (f.values.size() >= size_t(std::numeric_limits<uint32_t>::max()))
      throw Error("the growing field's grid is too large to contour");
    const Eigen::Vector3i d = f.dims;
    for (int k = 0; k < d.z(); ++k)
      for (int j = 0; j < d.y(); ++j)
        for (int i = 0; i < d.x(); ++i) {
          const Eigen::Vector3i a(i, j, k);
          const float fa = f.at(a);
          if (std::isnan(fa))
            continue;
          float lo = std::numeric_limits<float>::infinity(), hi = -lo;
          for (int axis = 0; axis < 3; ++axis) {
            Eigen::Vector3i b = a;
            ++b[axis];
            if (b[axis] >= d[axis])
              continue;
            const float fb = f.at(b);
            if (std::isnan(fb) || std::abs(f.layerAt(b) - f.layerAt(a)) > maxJump)
              continue;
            lo = std::min({lo, fa, fb});
            hi = std::max({hi, fa, fb});
          }
          if (!(lo < hi))
            continue;
          const size_t first = bucket(lo), last = bucket(hi);
          if (buckets_.size() <= last)
            buckets_.resize(last + 1);
          const uint32_t s = uint32_t(i) + uint32_t(d.x()) * (uint32_t(j) + uint32_t(d.y()) * k);
          for (size_t b = first; b <= last; ++b)
            buckets_[b].push_back(s);
        }
  }
  // Every sample an isosurface at g can pass, in ascending order.
  const std::vector<uint32_t>& at(double g) const {
    static const std::vector<uint32_t> none;
    const size_t b = bucket(g);
    return g >= 0.0 && b < buckets_.size() ? buckets_[b] : none;
  }

private:
  size_t bucket(double g) const { return size_t(std::max(0.0, std::floor(g / width_))); }
  double width_;
  std::vector<std::vector<uint32_t>> buckets_;
};

// Bounded spacing of the working surfaces: the next isovalue after g_(i-1) is the largest, up to
// one nominal step on, whose surface lies within the bound of the surfaces before it or the
// plate everywhere in the model. Its vertices are measured against the earlier surfaces (their
// triangles inside the voxels); where some are too far, the step is cut by the ratio the
// farthest needs (the distance grows about linearly with the step), and measured again. A
// vertex whose distance does not shrink with the step (G itself jumps there: the field gives
// no layer in between) would cut every step to nothing, so the vertices where G climbs slower
// than an eighth of its nominal rate are counted as unbounded instead.
class BoundedSpacing {
public:
  BoundedSpacing(const VoxelGrid& grid, const SampledField& field, ContourMethod method,
                 double maxJump, double bound, double thinnest, double nominalRate)
      : grid_(grid), field_(field), method_(method), bands_(field, maxJump), maxJump_(maxJump),
        target_(kMargin * bound), thinnest_(thinnest), slowest_(nominalRate / 8.0),
        earlier_(2.0 * grid.width) {}

  // The next isovalue after `previous`, `candidate` at most, and its isosurface.
  double next(double previous, double candidate, TriangleMesh& mesh) {
    double g = offSample(candidate);
    std::vector<double> distance;
    for (int attempt = 0;; ++attempt) {
      mesh = contour(g);
      measure(mesh, distance);
      // The largest cut the vertices ask for, but none that would leave the layer's thin
      // parts (its 5th percentile of thickness) thinner than the least layer height: where G
      // climbs several times faster in one place than another, both cannot hold, and the
      // thin side wins (the far vertices are counted as beyond the bound).
      double factor = 1.0;
      for (double d : distance)
        if (d > target_ && (g - previous) / d >= slowest_)
          factor = std::min(factor, target_ / d);
      bool floored = false;
      if (factor < 1.0 && thinnest_ > 0.0) {
        std::vector<double> inside;
        for (double d : distance)
          if (d > 0.0)
            inside.push_back(d);
        if (!inside.empty()) {
          const size_t at = inside.size() / 20;
          std::nth_element(inside.begin(), inside.begin() + long(at), inside.end());
          if (const double thin = inside[at]; thin * factor < thinnest_) {
            factor = std::min(1.0, thinnest_ / thin);
            floored = true;
          }
        }
      }
      if (factor >= 1.0 || attempt == kAttempts - 1)
        break;
      const double cut = offSample(previous + (g - previous) * factor * (floored ? 1.0 : 0.98));
      if (!(cut > previous && cut < g))
        break;
      g = cut;
      if (floored) {
        ++floored_;
        mesh = contour(g);
        measure(mesh, distance);
        break;
      }
    }
    // What is still beyond the bound, against every earlier surface.
    if (std::any_of(distance.begin(), distance.end(),
                    [&](double d) { return d > target_ / kMargin; }))
      measureFarther(mesh, distance);
    for (size_t v = 0; v < distance.size(); ++v)
      if (distance[v] > target_ / kMargin) {
        ++unbounded_;
        if (unboundedAt_.size() < 100)
          unboundedAt_.push_back(mesh.vertices[v]);
      }
    // What is printed from here on rests on this surface too.
    TriangleMesh inside;
    inside.vertices = mesh.vertices;
    for (const auto& t : mesh.triangles)
      if (inModel((mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0))
        inside.triangles.push_back(t);
    earlier_.insert(inside, layers_++);
    return g;
  }
  int64_t unbounded() const { return unbounded_; }
  int32_t floored() const { return floored_; }
  const std::vector<Eigen::Vector3d>& unboundedAt() const { return unboundedAt_; }

private:
  // Aimed a little inside the bound: the beads' samples lie between the vertices.
  static constexpr double kMargin = 0.92;
  static constexpr int kAttempts = 4;
  static constexpr int32_t kRecent = 6; // surfaces searched before all of them

  static double offSample(double g) {
    // A sample of G is an integer; an isovalue on one would put vertices on samples.
    return std::abs(g - std::round(g)) < 1e-6 ? g - 1e-3 : g;
  }
  TriangleMesh contour(double g) const {
    if (method_ != ContourMethod::DualContouring)
      return contourIsosurface(field_, g, method_, maxJump_);
    const Contourer c(field_, g, maxJump_, &bands_.at(g));
    return c.dual();
  }
  bool inModel(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i cell = ((p - grid_.origin) / grid_.width).array().floor().cast<int>();
    return grid_.voxelAt(cell) >= 0;
  }
  // Per vertex: its distance to the earlier surfaces or the plate, 0 outside the model, as far
  // as the last few surfaces tell: that can only make a vertex seem farther (the step is then
  // cut more than it needed).
  void measure(const TriangleMesh& mesh, std::vector<double>& distance) const {
    distance.assign(mesh.vertices.size(), 0.0);
    const double plate = grid_.origin.z();
    tbb::parallel_for(size_t(0), mesh.vertices.size(), [&](size_t v) {
      const Eigen::Vector3d& p = mesh.vertices[v];
      if (!inModel(p))
        return;
      // Mostly the surface just before is near enough, else one of the few before it.
      double d = std::min(std::max(0.0, p.z() - plate), earlier_.distance(p, layers_, layers_ - 1));
      if (d > target_)
        d = std::min(d, earlier_.distance(p, layers_ - 1, layers_ - kRecent));
      distance[v] = d;
    });
  }
  // The vertices `measure` left beyond the target, against every earlier surface.
  void measureFarther(const TriangleMesh& mesh, std::vector<double>& distance) const {
    tbb::parallel_for(size_t(0), mesh.vertices.size(), [&](size_t v) {
      if (distance[v] > target_)
        distance[v] = std::min(distance[v], earlier_.distance(mesh.vertices[v], layers_ - kRecent));
    });
  }

  const VoxelGrid& grid_;
  const SampledField& field_;
  ContourMethod method_;
  SampleBands bands_;
  double maxJump_, target_, thinnest_, slowest_;
  int32_t floored_ = 0;
  TriangleBins earlier_; // the surfaces so far, each tagged with its number
  int32_t layers_ = 0;
  int64_t unbounded_ = 0;
  std::vector<Eigen::Vector3d> unboundedAt_;
};

// The gap fillers of computeWorkingSurfaces, in place: out.layers gains them before the layers
// they lead up to, numbered again in order, with `crossing` (per layer, per region) beside them.
// `earlier` (empty) is left holding every layer, tagged with its place in out.layers.
void addGapFillers(WorkingSurfaces& out, std::vector<std::vector<uint8_t>>& crossing,
                   const VoxelGrid& grid, const TriangleMesh& model, TriangleBins& earlier) {
  const double plateZ = grid.origin.z(), w = grid.width;
  constexpr double kMargin = 0.92; // aimed inside the bound, as the spacing is
  constexpr int kMostFillers = 6;
  constexpr double kLeastArea = 1.0; // in voxel faces
  constexpr double kBelow = 0.5;     // the gap within 60 deg of the normal (its cosine)
  constexpr int32_t kRecent = 6;     // layers searched before all of them
  constexpr int32_t kEvery = std::numeric_limits<int32_t>::max();
  // Whether a filler's vertex lies in the model (over support, in a support voxel): the voxels
  // tell, and the model's inside test where one meets its surface (built at the first filler).
  // A part over support may also lie in a skin voxel outside the model, as its layer does there.
  std::optional<cgal::ModelInside> modelInside;
  auto inside = [&](const Eigen::Vector3d& p, bool support) {
    const Eigen::Vector3i c = ((p - grid.origin) / w).array().floor().cast<int>();
    const int32_t voxel = grid.voxelAt(c);
    if (voxel < 0)
      return false;
    const uint8_t f = grid.flags[size_t(voxel)];
    if (f & VoxelGrid::Support)
      return support;
    return support || !(f & VoxelGrid::Boundary) || (*modelInside)(p);
  };
  const double bound = out.maxLayerHeight, target = kMargin * bound;
  std::vector<WorkingSurface> layers;
  std::vector<std::vector<uint8_t>> crossings;
  for (size_t n = 0; n < out.layers.size(); ++n) {
    WorkingSurface& layer = out.layers[n];
    const TriangleMesh& mesh = layer.mesh;
    // Each vertex's nearest earlier material: the layers before, or the plate below.
    std::vector<Eigen::Vector3d> nearest(mesh.vertices.size());
    std::vector<double> distance(mesh.vertices.size(), 0.0);
    // Most vertices lie within the bound of the last few layers, which the first triangle
    // found within it tells; the others, and the corners of far triangles (whose nearest point
    // the fillers move towards), get their nearest earlier material. A vertex within the bound
    // and of no far triangle keeps distance 0.
    const int32_t recent = int32_t(layers.size()) - kRecent;
    auto measure = [&](size_t v) {
      const Eigen::Vector3d& p = mesh.vertices[v];
      const TriangleBins::Nearest c = earlier.nearest(p, std::numeric_limits<int32_t>::max(),
                                                      std::numeric_limits<int32_t>::min(), 4);
      const double plate = std::max(0.0, p.z() - plateZ);
      if (plate <= c.distance) {
        nearest[v] = Eigen::Vector3d(p.x(), p.y(), std::min(p.z(), plateZ));
        distance[v] = plate;
      } else {
        nearest[v] = c.point;
        distance[v] = c.distance;
      }
    };
    std::vector<uint8_t> exact(mesh.vertices.size(), 0);
    if (n > 0) {
      tbb::parallel_for(size_t(0), mesh.vertices.size(), [&](size_t v) {
        const Eigen::Vector3d& p = mesh.vertices[v];
        if (p.z() - plateZ <= bound || earlier.within(p, bound, kEvery, recent) ||
            earlier.within(p, bound, recent))
          return;
        measure(v);
        exact[v] = 1;
      });
      std::vector<int32_t> corners;
      for (const auto& tri : mesh.triangles)
        if (exact[size_t(tri[0])] || exact[size_t(tri[1])] || exact[size_t(tri[2])])
          for (int32_t v : tri)
            if (!exact[size_t(v)])
              corners.push_back(v);
      std::sort(corners.begin(), corners.end());
      corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
      tbb::parallel_for(size_t(0), corners.size(), [&](size_t i) { measure(size_t(corners[i])); });
    }
    // The far part: the triangles with a vertex beyond the bound (one whose nearest material
    // lies beyond the search is left as it is).
    std::vector<int32_t> far;
    double farthest = 0.0;
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      const Eigen::Vector3d normal = mesh.areaNormal(int32_t(t)).normalized();
      double d = 0.0;
      bool known = true, below = true;
      for (int32_t v : tri) {
        const double dv = distance[size_t(v)];
        d = std::max(d, dv);
        known = known && std::isfinite(dv);
        // The gap a filler bridges lies under the layer; material beside it (a wall the layer
        // runs along) is no gap to fill, and a filler there would hug the wall.
        if (known && dv > 0.0)
          below = below && std::abs((mesh.vertices[size_t(v)] - nearest[size_t(v)]).dot(normal)) >=
                               kBelow * dv;
      }
      if (known && below && d > bound) {
        far.push_back(int32_t(t));
        farthest = std::max(farthest, d);
      }
    }
    // The far part's vertices, each once, and those over support.
    std::vector<int32_t> farVertices;
    std::vector<uint8_t> onSupport(mesh.vertices.size(), 0);
    {
      std::vector<uint8_t> seen(mesh.vertices.size(), 0);
      for (int32_t t : far)
        for (int32_t v : mesh.triangles[size_t(t)]) {
          if (layer.isSupport(t))
            onSupport[size_t(v)] = 1;
          if (!seen[size_t(v)]) {
            seen[size_t(v)] = 1;
            farVertices.push_back(v);
          }
        }
    }
    const int fillers =
        far.empty() ? 0 : std::min(kMostFillers, int(std::ceil(farthest / target)) - 1);
    for (int k = 1; k <= fillers; ++k) {
      const double f = double(k) / double(fillers + 1);
      TriangleMesh part;
      std::vector<uint8_t> flags;
      std::vector<int32_t> index(mesh.vertices.size(), -1);
      // The far part's vertices moved, and which of them lie in the model.
      std::vector<Eigen::Vector3d> moved(mesh.vertices.size());
      std::vector<uint8_t> in(mesh.vertices.size(), 0);
      if (!modelInside)
        modelInside.emplace(model);
      tbb::parallel_for(size_t(0), farVertices.size(), [&](size_t i) {
        const size_t v = size_t(farVertices[i]);
        moved[v] = nearest[v] + f * (mesh.vertices[v] - nearest[v]);
        in[v] = inside(moved[v], onSupport[v] != 0);
      });
      for (int32_t t : far) {
        const auto& corners = mesh.triangles[size_t(t)];
        if (!in[size_t(corners[0])] || !in[size_t(corners[1])] || !in[size_t(corners[2])])
          continue;
        std::array<int32_t, 3> tri;
        for (int c = 0; c < 3; ++c) {
          const int32_t v = corners[size_t(c)];
          if (index[size_t(v)] < 0) {
            index[size_t(v)] = int32_t(part.vertices.size());
            part.vertices.push_back(moved[size_t(v)]);
          }
          tri[size_t(c)] = index[size_t(v)];
        }
        // Where the nearest material is one point for all three corners, none is left.
        const Eigen::Vector3d& a = part.vertices[size_t(tri[0])];
        if ((part.vertices[size_t(tri[1])] - a).cross(part.vertices[size_t(tri[2])] - a).norm() <
            2e-12 * w * w)
          continue;
        part.triangles.push_back(tri);
        flags.push_back(layer.support.empty() ? 0 : layer.support[size_t(t)]);
      }
      // Less than a bead's square: no path would cover it (mending only takes away).
      if (part.triangles.empty() || part.area() < kLeastArea * w * w)
        continue;
      // A part of a layer may touch itself at a corner: its vertices are split there.
      Mending mending = mendSurface(part, flags, w, true);
      CrossingRemoval& c = mending.crossings;
      out.slivers += mending.slivers;
      out.creasesCut += mending.creases;
      out.crossingsRemoved += c.removed;
      if (part.triangles.empty() || part.area() < kLeastArea * w * w)
        continue;
      WorkingSurface filler;
      filler.gapFiller = true;
      filler.isovalue = filler.previousIsovalue = layer.previousIsovalue;
      filler.mesh = std::move(part);
      filler.regions = c.regions;
      filler.region = std::move(c.region);
      filler.area = filler.mesh.area();
      if (std::find(flags.begin(), flags.end(), 1) != flags.end())
        filler.support = std::move(flags);
      out.triangles += int64_t(filler.mesh.triangles.size());
      out.regions += filler.regions;
      ++out.gapFillers;
      out.gapFillerArea += filler.area;
      earlier.insert(filler.mesh, int32_t(layers.size()));
      layers.push_back(std::move(filler));
      crossings.push_back(std::move(c.crossing));
    }
    earlier.insert(layer.mesh, int32_t(layers.size()));
    layers.push_back(std::move(layer));
    crossings.push_back(std::move(crossing[n]));
  }
  for (size_t n = 0; n < layers.size(); ++n)
    layers[n].index = int32_t(n) + 1;
  out.layers = std::move(layers);
  crossing = std::move(crossings);
}

} // namespace

SurfaceFairness measureFairness(const std::vector<WorkingSurface>& layers, double voxelWidth,
                                const std::vector<std::vector<uint8_t>>* crossing) {
  SurfaceFairness out;
  const double tiny = 1e-6 * voxelWidth * voxelWidth;
  // Per layer, in parallel; gathered in layer order.
  struct PerLayer {
    std::vector<float> angles;
    std::vector<Eigen::Vector3d> folded, degenerate;
    std::vector<uint8_t> intersecting;
    std::vector<Eigen::Vector3d> intersectingAt;
  };
  std::vector<PerLayer> per(layers.size());
  tbb::parallel_for(size_t(0), layers.size(), [&](size_t n) {
    const WorkingSurface& layer = layers[n];
    const TriangleMesh& m = layer.mesh;
    PerLayer& o = per[n];
    std::vector<Eigen::Vector3d> normal(m.triangles.size());
    auto centroid = [&](size_t t) {
      const auto& f = m.triangles[t];
      return Eigen::Vector3d(
          (m.vertices[size_t(f[0])] + m.vertices[size_t(f[1])] + m.vertices[size_t(f[2])]) / 3.0);
    };
    for (size_t t = 0; t < m.triangles.size(); ++t) {
      const Eigen::Vector3d n = m.areaNormal(int32_t(t));
      if (0.5 * n.norm() < tiny)
        o.degenerate.push_back(centroid(t));
      normal[t] = n.normalized();
    }
    for (const auto& [a, b, t, u] : interiorEdges(m)) {
      const double cosine = std::clamp(normal[size_t(t)].dot(normal[size_t(u)]), -1.0, 1.0);
      const float angle = float(std::acos(cosine) * 180.0 / 3.14159265358979323846);
      o.angles.push_back(angle);
      if (angle > 120.0f)
        o.folded.push_back(0.5 * (m.vertices[size_t(a)] + m.vertices[size_t(b)]));
    }
    const bool labelled = layer.region.size() == m.triangles.size() && layer.regions > 0;
    o.intersecting =
        crossing
            ? (*crossing)[n]
            : cgal::selfIntersectingRegions(m, labelled ? layer.region : std::vector<int32_t>(),
                                            labelled ? layer.regions : 1);
    for (size_t r = 0; r < o.intersecting.size(); ++r)
      if (o.intersecting[r])
        for (size_t t = 0; t < m.triangles.size(); ++t)
          if (!labelled || layer.region[t] == int32_t(r)) {
            o.intersectingAt.push_back(centroid(t));
            break;
          }
  });
  std::vector<float> angles;
  constexpr size_t kLocations = 100;
  for (size_t n = 0; n < layers.size(); ++n) {
    PerLayer& o = per[n];
    angles.insert(angles.end(), o.angles.begin(), o.angles.end());
    out.degenerate += int64_t(o.degenerate.size());
    out.regions += int64_t(o.intersecting.size());
    out.selfIntersecting += std::count(o.intersecting.begin(), o.intersecting.end(), 1);
    const int32_t index = layers[n].index;
    for (const Eigen::Vector3d& p : o.folded)
      if (out.foldedAt.size() < kLocations)
        out.foldedAt.emplace_back(index, p);
    for (const Eigen::Vector3d& p : o.intersectingAt)
      if (out.selfIntersectingAt.size() < kLocations)
        out.selfIntersectingAt.emplace_back(index, p);
    for (const Eigen::Vector3d& p : o.degenerate)
      if (out.degenerateAt.size() < kLocations)
        out.degenerateAt.emplace_back(index, p);
  }
  out.interiorEdges = int64_t(angles.size());
  for (float a : angles) {
    out.over30 += a > 30.0f;
    out.folded += a > 120.0f;
    out.over150 += a > 150.0f;
  }
  if (!angles.empty()) {
    auto quantile = [&](double q) {
      const size_t k = std::min(angles.size() - 1, size_t(q * double(angles.size())));
      std::nth_element(angles.begin(), angles.begin() + std::ptrdiff_t(k), angles.end());
      return double(angles[k]);
    };
    out.p50Deg = quantile(0.5);
    out.p90Deg = quantile(0.9);
    out.p99Deg = quantile(0.99);
  }
  return out;
}

namespace {

// The region a layer's support part covers (Fig. 14c): the support voxels, the skin voxels that
// hold the part up (loadBearingSkin), and the model's voxels a column holds up (the
// voxelization is conservative, so they reach past the model's surface, and a column continues
// through them to it). Its boundary is the 1/2 level of the region's indicator interpolated
// between the cells' centres, which cuts the voxels' stairs into slopes that a spiral's first
// pass can follow.
class SupportRegion {
public:
  // The support voxels, and the cells of `skin` (the load-bearing skin voxels).
  SupportRegion(const VoxelGrid& grid, const std::vector<int32_t>& skin)
      : grid_(grid), in_(size_t(grid.cellCount()), 0) {
    for (int32_t v : skin)
      in_[size_t(grid.linearIndex(grid.voxels[size_t(v)]))] = 1;
    for (int32_t v = 0; v < int32_t(grid.size()); ++v)
      if (grid.flags[size_t(v)] & VoxelGrid::Support) {
        const Eigen::Vector3i& c = grid.voxels[size_t(v)];
        in_[size_t(grid.linearIndex(c))] = 1;
        const Eigen::Vector3i above = c + Eigen::Vector3i::UnitZ();
        const int32_t u = grid.voxelAt(above);
        if (u >= 0 && !(grid.flags[size_t(u)] & VoxelGrid::Support))
          in_[size_t(grid.linearIndex(above))] = 1;
      }
  }

  // Whether p may lie in the region: a cell of it or a neighbour's.
  bool near(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = grid_.cellOf(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (inside(c + Eigen::Vector3i(dx, dy, dz)))
            return true;
    return false;
  }

  // The indicator, trilinear between the cells' centres.
  double level(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = (p - grid_.origin) / grid_.width - Eigen::Vector3d::Constant(0.5);
    const Eigen::Vector3i c = q.array().floor().cast<int>().matrix();
    const Eigen::Vector3d f = q - c.cast<double>();
    double sum = 0.0;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3i o(k & 1, (k >> 1) & 1, (k >> 2) & 1);
      if (inside(c + o))
        sum += (o.x() ? f.x() : 1.0 - f.x()) * (o.y() ? f.y() : 1.0 - f.y()) *
               (o.z() ? f.z() : 1.0 - f.z());
    }
    return sum;
  }

  // Cuts the faces flagged outside the model (1) to the region's 1/2 level; the faces inside
  // it (0) stay. New corners on an edge are shared by the faces on both sides.
  void trim(TriangleMesh& mesh, std::vector<uint8_t>& flags) const {
    std::vector<double> value(mesh.vertices.size(), 0.0);
    std::vector<uint8_t> needed(mesh.vertices.size(), 0);
    for (size_t t = 0; t < mesh.triangles.size(); ++t)
      if (flags[t])
        for (int32_t v : mesh.triangles[t])
          needed[size_t(v)] = 1;
    for (size_t v = 0; v < value.size(); ++v)
      if (needed[v])
        value[v] = level(mesh.vertices[v]) - 0.5;
    std::map<std::pair<int32_t, int32_t>, int32_t> cut;
    auto crossing = [&](int32_t a, int32_t b) {
      if (a > b)
        std::swap(a, b);
      const auto [it, added] = cut.try_emplace({a, b}, int32_t(mesh.vertices.size()));
      if (added) {
        // From the end first by its coordinates: the same point to the bit whichever way the
        // edge is numbered.
        const Eigen::Vector3d &pa = mesh.vertices[size_t(a)], &pb = mesh.vertices[size_t(b)];
        if (std::lexicographical_compare(pb.data(), pb.data() + 3, pa.data(), pa.data() + 3))
          std::swap(a, b);
        // A cut next to a corner is moved onto it: the sliver it would leave collapses and is
        // dropped when the copies are welded.
        double s = value[size_t(a)] / (value[size_t(a)] - value[size_t(b)]);
        s = s < 0.02 ? 0.0 : s > 0.98 ? 1.0 : s;
        const Eigen::Vector3d p =
            mesh.vertices[size_t(a)] + s * (mesh.vertices[size_t(b)] - mesh.vertices[size_t(a)]);
        mesh.vertices.push_back(p);
      }
      return it->second;
    };
    std::vector<std::array<int32_t, 3>> triangles;
    std::vector<uint8_t> kept;
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      const std::array<int32_t, 3> f = mesh.triangles[t];
      if (!flags[t]) {
        triangles.push_back(f);
        kept.push_back(0);
        continue;
      }
      // The polygon of the face where the level is at least 1/2 (Sutherland-Hodgman).
      std::vector<int32_t> polygon;
      for (int e = 0; e < 3; ++e) {
        const int32_t a = f[size_t(e)], b = f[size_t((e + 1) % 3)];
        const bool aIn = value[size_t(a)] >= 0.0, bIn = value[size_t(b)] >= 0.0;
        if (aIn)
          polygon.push_back(a);
        if (aIn != bIn)
          polygon.push_back(crossing(a, b));
      }
      // Fanned from its least corner by coordinates: the same triangles whichever corner
      // corefinement started the face at.
      if (!polygon.empty())
        std::rotate(polygon.begin(),
                    std::min_element(polygon.begin(), polygon.end(),
                                     [&](int32_t x, int32_t y) {
                                       const Eigen::Vector3d &p = mesh.vertices[size_t(x)],
                                                             &q = mesh.vertices[size_t(y)];
                                       return std::lexicographical_compare(p.data(), p.data() + 3,
                                                                           q.data(), q.data() + 3);
                                     }),
                    polygon.end());
      for (size_t k = 1; k + 1 < polygon.size(); ++k) {
        triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
        kept.push_back(1);
      }
    }
    mesh.triangles = std::move(triangles);
    flags = std::move(kept);
  }

private:
  bool inside(const Eigen::Vector3i& c) const {
    return grid_.contains(c) && in_[size_t(grid_.linearIndex(c))] != 0;
  }

  const VoxelGrid& grid_;
  std::vector<uint8_t> in_;
};

// The surfaces trimmed by the model (Fig. 7), with supports cut along its surface and their
// parts outside it kept over the support region (flagged 1 in `outside`). Only the triangles
// near the model's surface are corefined (ModelCells); the rest are kept or dropped by the side
// of their cells, which is the side corefinement would give them. The near parts go to CGAL in
// groups of layers (more on larger models), in parallel; the result does not depend on the grouping
// (canonicalOrder welds and orders each layer afterwards).
std::vector<TriangleMesh> trimAtModel(const std::vector<TriangleMesh>& surfaces,
                                      const TriangleMesh& model, double cell,
                                      const SupportRegion* supportRegion,
                                      std::vector<std::vector<uint8_t>>& outside,
                                      int64_t& fallbacks) {
  const size_t count = surfaces.size();
  const ModelCells cells(model, cell);
  std::vector<TriangleMesh> near(count);
  std::vector<std::vector<std::array<int32_t, 3>>> far(count); // into the surface's vertices
  std::vector<std::vector<uint8_t>> farOutside(count);
  tbb::parallel_for(size_t(0), count, [&](size_t n) {
    const TriangleMesh& s = surfaces[n];
    near[n].vertices = s.vertices;
    for (const auto& t : s.triangles) {
      const Eigen::Vector3d& a = s.vertices[size_t(t[0])];
      const Eigen::Vector3d& b = s.vertices[size_t(t[1])];
      const Eigen::Vector3d& c = s.vertices[size_t(t[2])];
      switch (cells.side(a, b, c)) {
      case ModelCells::Near:
        near[n].triangles.push_back(t);
        break;
      case ModelCells::Inside:
        far[n].push_back(t);
        farOutside[n].push_back(0);
        break;
      case ModelCells::Outside:
        if (supportRegion && supportRegion->near((a + b + c) / 3.0)) {
          far[n].push_back(t);
          farOutside[n].push_back(1);
        }
        break;
      }
    }
    numberVerticesByUse(near[n]);
  });
  // Groups of consecutive layers with about as many near triangles each, at least four and
  // about 80 000 triangles each beyond that. Corefinement costs more than linearly
  // in its triangles, and each group corefines the whole model: on the Armadillo (1.25 M near
  // triangles) 16 groups trim in 5.6 s and 4 in 7.2 s; on the Bunny 16 take 1.7 s and 4 1.3 s.
  size_t total = 0;
  for (const TriangleMesh& m : near)
    total += m.triangles.size();
  const size_t groups = std::clamp<size_t>(total / 80000, 4, 64);
  std::vector<size_t> first{0};
  for (size_t n = 0, sum = 0; n < count; ++n) {
    sum += near[n].triangles.size();
    if (first.size() < groups && sum * groups >= total * first.size() && n + 1 < count)
      first.push_back(n + 1);
  }
  first.push_back(count);
  std::vector<TriangleMesh> out(count);
  if (supportRegion)
    outside.assign(count, {});
  std::atomic<int64_t> fallbackCount{0};
  const bool exact = cgal::corefinementSafe(model);
  tbb::parallel_for(size_t(0), first.size() - 1, [&](size_t g) {
    const std::vector<TriangleMesh> group(
        std::make_move_iterator(near.begin() + long(first[g])),
        std::make_move_iterator(near.begin() + long(first[g + 1])));
    std::vector<std::vector<uint8_t>> flags;
    int64_t failed = 0;
    std::vector<TriangleMesh> trimmed =
        supportRegion
            ? cgal::cutAtModel(
                  group, model, [&](const Eigen::Vector3d& c) { return supportRegion->near(c); },
                  flags, &failed, exact)
            : cgal::clipInside(group, model, &failed, exact);
    fallbackCount += failed;
    for (size_t k = 0; k < trimmed.size(); ++k) {
      out[first[g] + k] = std::move(trimmed[k]);
      if (supportRegion)
        outside[first[g] + k] = std::move(flags[k]);
    }
  });
  // The far parts joined to them at the vertices they share (corefinement keeps a surface's
  // vertices where they were, to the bit), so that a support face's cut below sees one edge.
  tbb::parallel_for(size_t(0), count, [&](size_t n) {
    TriangleMesh& m = out[n];
    std::unordered_map<Eigen::Vector3d, int32_t, PositionHash, PositionEqual> at;
    at.reserve(m.vertices.size());
    for (size_t v = 0; v < m.vertices.size(); ++v)
      at.try_emplace(m.vertices[v], int32_t(v));
    std::vector<int32_t> index(surfaces[n].vertices.size(), -1);
    for (auto t : far[n]) {
      for (int32_t& v : t) {
        if (index[size_t(v)] < 0) {
          const Eigen::Vector3d& p = surfaces[n].vertices[size_t(v)];
          const auto [it, added] = at.try_emplace(p, int32_t(m.vertices.size()));
          if (added)
            m.vertices.push_back(p);
          index[size_t(v)] = it->second;
        }
        v = index[size_t(v)];
      }
      m.triangles.push_back(t);
    }
    if (supportRegion)
      outside[n].insert(outside[n].end(), farOutside[n].begin(), farOutside[n].end());
    numberVerticesByUse(m);
  });
  fallbacks = fallbackCount;
  return out;
}

} // namespace

std::vector<int32_t> loadBearingSkin(const VoxelGrid& grid, const GrowingField& growing) {
  const auto skin = [&](int32_t v) { return !(grid.flags[size_t(v)] & VoxelGrid::Interior); };
  const auto layerOf = [&](int32_t v) { return growing.layer[size_t(v)]; };
  std::vector<uint8_t> kept(size_t(grid.size()), 0);
  std::vector<int32_t> pending;
  // Keeps v's earlier neighbours when it has some and all of them are skin voxels.
  const auto holdUp = [&](int32_t v) {
    if (grid.voxels[size_t(v)].z() == 0 || layerOf(v) <= 0)
      return; // on the plate, or missed
    std::array<int32_t, kStableNeighbors.size()> earlier;
    size_t count = 0;
    bool inside = false;
    forEachStableNeighbor(grid, v, [&](int32_t n) {
      if (layerOf(n) > 0 && layerOf(n) < layerOf(v)) {
        earlier[count++] = n;
        inside |= !skin(n);
      }
    });
    if (inside)
      return;
    for (size_t i = 0; i < count; ++i)
      if (!kept[size_t(earlier[i])]) {
        kept[size_t(earlier[i])] = 1;
        pending.push_back(earlier[i]);
      }
  };
  for (int32_t v = 0; v < int32_t(grid.size()); ++v)
    if (!skin(v))
      holdUp(v);
  while (!pending.empty()) {
    const int32_t v = pending.back();
    pending.pop_back();
    holdUp(v);
  }
  std::vector<int32_t> out;
  for (int32_t v = 0; v < int32_t(grid.size()); ++v)
    if (kept[size_t(v)])
      out.push_back(v);
  return out;
}

WorkingSurfaces computeWorkingSurfaces(const VoxelGrid& grid, const GrowingField& growing,
                                       const TriangleMesh& model, const SurfaceOptions& options,
                                       Progress* progress) {
  Stopwatch total;
  WorkingSurfaces out;
  const double w = grid.width;
  const double height = options.layerHeight > 0.0 ? options.layerHeight : 1.25 * w;
  if (!std::isfinite(height))
    throw Error("--layer-height must be a positive number of millimetres");
  out.calibration = options.calibration;
  out.layerHeight = height;
  out.rate = measureFieldRate(grid, growing, options.maxJump);
  out.isovalueStep = options.calibration == LayerCalibration::Measured ? height * out.rate.perMm
                                                                       : height / (1.25 * w);
  const double maxJump = options.maxJump * out.rate.perVoxel;
  const double top = growing.layers > 0 ? double(growing.layers) : 0.0; // G's largest value
  const SampledField field = sampleGrowingField(grid, growing);

  // The isovalues, each with its isosurface S*_i.
  Stopwatch clock;
  std::vector<double> isovalues;
  std::vector<TriangleMesh> raw;
  out.maxLayerHeight = options.maxLayerHeight > 0.0   ? options.maxLayerHeight
                       : options.maxLayerHeight < 0.0 ? 1.25 * height
                                                      : 0.0;
  if (out.maxLayerHeight > 0.0) {
    out.minLayerHeight = options.minLayerHeight >= 0.0 ? options.minLayerHeight : 0.1 * height;
    BoundedSpacing spacing(grid, field, options.method, maxJump, out.maxLayerHeight,
                           out.minLayerHeight, out.isovalueStep / height);
    const int32_t uniformCount =
        growing.layers > 0 ? int32_t(std::ceil((growing.layers - 0.5) / out.isovalueStep)) : 0;
    for (double previous = 0.5;;) {
      // The first surface half a step above the platform (isovalueOf), then a step at most,
      // while below the top of G (half a step over it: the last layer's middle).
      const double step = isovalues.empty() ? 0.5 * out.isovalueStep : out.isovalueStep;
      if (out.layersThinned == 0 ? int32_t(isovalues.size()) >= uniformCount
                                 : previous + step >= top + 0.5 * out.isovalueStep)
        break;
      // Until a step is cut, the isovalues are isovalueOf's, to the last bit.
      const double candidate = out.layersThinned == 0
                                   ? isovalueOf(int32_t(isovalues.size()) + 1, out.isovalueStep)
                                   : previous + step;
      TriangleMesh mesh;
      const double g = spacing.next(previous, candidate, mesh);
      out.layersThinned += g < candidate;
      isovalues.push_back(g);
      raw.push_back(std::move(mesh));
      previous = g;
      reportProgress(progress, 0.4 * std::min(1.0, g / std::max(1.0, top)));
      checkCancel(progress);
    }
    out.unboundedVertices = spacing.unbounded();
    out.layersAtMinimum = spacing.floored();
    out.unboundedAt = spacing.unboundedAt();
    out.secondsSpacing = clock.seconds();
    clock = Stopwatch(); // the contours are the spacing's: what follows is their clean-up
  } else {
    const int32_t count =
        growing.layers > 0 ? int32_t(std::ceil((growing.layers - 0.5) / out.isovalueStep)) : 0;
    isovalues.resize(size_t(std::max(0, count)));
    raw.resize(isovalues.size());
    std::atomic<int> done{0};
    tbb::parallel_for(
        tbb::blocked_range<int32_t>(0, count), [&](const tbb::blocked_range<int32_t>& r) {
          for (int32_t n = r.begin(); n != r.end(); ++n) {
            isovalues[size_t(n)] = isovalueOf(n + 1, out.isovalueStep);
            raw[size_t(n)] =
                contourIsosurface(field, isovalues[size_t(n)], options.method, maxJump);
            reportProgress(progress, 0.4 * double(++done) / double(std::max(1, count)));
          }
        });
  }
  const int32_t count = int32_t(isovalues.size());
  tbb::parallel_for(size_t(0), raw.size(), [&](size_t n) {
    dropDegenerate(raw[n], 1e-12 * w * w);
    splitPinchedVertices(raw[n]);
  });
  for (const TriangleMesh& m : raw)
    out.untrimmedTriangles += int64_t(m.triangles.size());
  out.secondsContour = clock.seconds();

  // Trim the layers by the model (Fig. 7): their boundaries land on its surface.
  clock = Stopwatch();
  // With supports, the parts over support voxels are kept too: the surfaces are cut along the
  // model's surface, and their parts outside it are trimmed to the support region.
  // So are the parts over the skin voxels that hold the part up.
  std::vector<std::vector<uint8_t>> support;
  std::optional<SupportRegion> supportRegion;
  const std::vector<int32_t> skin =
      options.bearingSkin ? loadBearingSkin(grid, growing) : std::vector<int32_t>{};
  out.bearingSkinVoxels = int64_t(skin.size());
  if (!skin.empty() || std::any_of(grid.flags.begin(), grid.flags.end(),
                                   [](uint8_t f) { return f & VoxelGrid::Support; }))
    supportRegion.emplace(grid, skin);
  std::vector<TriangleMesh> trimmed = trimAtModel(
      raw, model, w, supportRegion ? &*supportRegion : nullptr, support, out.trimFallbacks);
  if (supportRegion)
    tbb::parallel_for(size_t(0), trimmed.size(),
                      [&](size_t n) { supportRegion->trim(trimmed[n], support[n]); });
  out.secondsTrim = clock.seconds();
  reportProgress(progress, 0.8);

  clock = Stopwatch();
  // Each layer mended on its own, in parallel; gathered in layer order.
  struct Mended {
    std::optional<WorkingSurface> layer;
    int64_t slivers = 0, creases = 0, crossings = 0;
    std::vector<uint8_t> crossing; // per region
    double supportArea = 0.0;
  };
  std::vector<Mended> mended(static_cast<size_t>(count));
  tbb::parallel_for(int32_t(0), count, [&](int32_t n) {
    TriangleMesh& mesh = trimmed[size_t(n)];
    if (mesh.triangles.empty())
      return;
    Mended& o = mended[size_t(n)];
    std::vector<uint8_t> flags = supportRegion ? std::move(support[size_t(n)])
                                               : std::vector<uint8_t>(mesh.triangles.size(), 0);
    Mending mending = mendSurface(mesh, flags, w, false);
    CrossingRemoval& crossings = mending.crossings;
    o.slivers = mending.slivers;
    o.creases = mending.creases;
    o.crossings = crossings.removed;
    if (mesh.triangles.empty())
      return;
    WorkingSurface& layer = o.layer.emplace();
    layer.index = n + 1;
    layer.isovalue = isovalues[size_t(n)];
    layer.previousIsovalue = n > 0 ? isovalues[size_t(n) - 1] : 0.5;
    layer.mesh = std::move(mesh);
    layer.regions = crossings.regions;
    layer.region = std::move(crossings.region);
    o.crossing = std::move(crossings.crossing); // as removeCrossings's last test left them
    layer.area = layer.mesh.area();
    if (std::find(flags.begin(), flags.end(), 1) != flags.end()) {
      for (size_t t = 0; t < flags.size(); ++t)
        if (flags[t])
          o.supportArea += 0.5 * layer.mesh.areaNormal(int32_t(t)).norm();
      layer.support = std::move(flags);
    }
  });
  std::vector<std::vector<uint8_t>> crossing;
  for (Mended& o : mended) {
    out.slivers += o.slivers;
    out.creasesCut += o.creases;
    out.crossingsRemoved += o.crossings;
    out.supportArea += o.supportArea;
    if (!o.layer)
      continue;
    out.triangles += int64_t(o.layer->mesh.triangles.size());
    out.regions += o.layer->regions;
    out.layers.push_back(std::move(*o.layer));
    crossing.push_back(std::move(o.crossing));
  }
  out.secondsMend = clock.seconds();

  // Gap fillers: where a layer still lies farther than the bound from everything printed before
  // it (G jumps there, or the step was held back by the thin side), its far part is moved
  // towards the nearest earlier material in even steps, each a partial layer printed before it.
  TriangleBins earlier(2.0 * w);
  bool filled = false; // `earlier` holds every layer
  if (out.maxLayerHeight > 0.0 && options.gapFillers) {
    clock = Stopwatch();
    addGapFillers(out, crossing, grid, model, earlier);
    filled = true;
    out.secondsFillers = clock.seconds();
  }

  // Layer thickness (Fig. 15): area-weighted samples of each layer, their distance to the
  // layers printed before it (as the orientations of §5.2 measure it: the nearest earlier
  // layer, which for the governed growth need not be layer i - 1).
  clock = Stopwatch();
  std::vector<double> distances;
  // One sample per w^2 of area, fewer on very large models (at most about 300 000).
  double totalArea = 0.0;
  for (const WorkingSurface& layer : out.layers)
    totalArea += layer.area;
  const double sampleArea = std::max(w * w, totalArea / 3e5);
  std::vector<Eigen::Vector3d> points;
  std::vector<double> d;
  for (size_t n = 0; n < out.layers.size(); ++n) {
    const TriangleMesh& mesh = out.layers[n].mesh;
    points.clear();
    if (n > 0)
      for (const auto& t : mesh.triangles) {
        const Eigen::Vector3d& a = mesh.vertices[t[0]];
        const Eigen::Vector3d& b = mesh.vertices[t[1]];
        const Eigen::Vector3d& c = mesh.vertices[t[2]];
        // At least the centroid; a triangle over sampleArea gets a grid of samples.
        const double area = 0.5 * (b - a).cross(c - a).norm();
        if (area < sampleArea && (std::hash<double>()(a.x() + b.y() + c.z()) % 1000) >=
                                     size_t(1000.0 * area / sampleArea))
          continue;
        const int m = std::clamp(int(std::sqrt(area / sampleArea)), 1, 8);
        for (int u = 0; u < m; ++u)
          for (int v = 0; u + v < m; ++v)
            points.push_back(a + (b - a) * ((u + 1.0 / 3.0) / m) + (c - a) * ((v + 1.0 / 3.0) / m));
      }
    d.resize(points.size());
    tbb::parallel_for(size_t(0), points.size(),
                      [&](size_t i) { d[i] = earlier.distance(points[i], int32_t(n)); });
    for (double x : d)
      if (std::isfinite(x))
        distances.push_back(x);
    if (!filled)
      earlier.insert(mesh, int32_t(n));
    reportProgress(progress, 0.8 + 0.2 * double(n + 1) / double(out.layers.size()));
  }
  LayerThickness& th = out.thickness;
  th.samples = int64_t(distances.size());
  if (!distances.empty()) {
    std::sort(distances.begin(), distances.end());
    const double sum = std::accumulate(distances.begin(), distances.end(), 0.0);
    th.mean = sum / double(distances.size());
    double squares = 0.0;
    for (double x : distances)
      squares += (x - th.mean) * (x - th.mean);
    th.stddev = std::sqrt(squares / double(distances.size()));
    auto percentile = [&](double p) {
      return distances[std::min(distances.size() - 1, size_t(p * double(distances.size())))];
    };
    th.p05 = percentile(0.05);
    th.p95 = percentile(0.95);
    th.ratio = th.mean / w;
    th.nominal = height;
    th.maxAllowed = out.maxLayerHeight;
    if (th.maxAllowed > 0.0)
      th.beyondMax = double(distances.end() -
                            std::upper_bound(distances.begin(), distances.end(), th.maxAllowed)) /
                     double(distances.size());
    const int bins = std::max(1, options.histogramBins);
    th.histogramMin = 0.0;
    th.binWidth = std::max(percentile(0.995), 1e-9) / bins;
    th.histogram.assign(size_t(bins), 0);
    for (double x : distances)
      ++th.histogram[size_t(std::min(bins - 1, int(x / th.binWidth)))];
  }
  out.secondsThickness = clock.seconds();
  clock = Stopwatch();
  out.fairness = measureFairness(out.layers, w, &crossing);
  out.secondsFairness = clock.seconds();
  out.secondsTotal = total.seconds();
  return out;
}

} // namespace accrete::core
