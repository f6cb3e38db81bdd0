#include "accrete/core/plan_io.h"

#include "accrete/core/errors.h"
#include "accrete/core/ply.h"
#include "accrete/core/print_head.h"
#include "accrete/core/report.h"
#include "accrete/core/resources.h"
#include "accrete/core/robot_poses.h"
#include "accrete/core/version.h"

#include "printed_material.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

namespace accrete::core {

namespace {

// A PLY column read back as an int32 value (a layer, a region, a peel count): whatever the file
// stored it as, a value with no int32 to be is a damaged file, not a number to convert.
int32_t int32Of(double v, const char* what, const std::string& file) {
  if (!(v >= double(std::numeric_limits<int32_t>::min()) &&
        v <= double(std::numeric_limits<int32_t>::max())))
    throw Error(std::string(what) + " is out of range", file);
  return int32_t(v);
}

std::string exact(double value) {
  std::ostringstream out;
  out << std::setprecision(17) << value;
  return out.str();
}

// Flushes a file written in full and names it when the write failed.
void finishWriting(std::ofstream& out, const std::filesystem::path& path) {
  out.flush();
  if (!out)
    throw Error(std::string("cannot write: ") + std::strerror(errno), path.string());
}

void writeText(const std::string& text, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  finishWriting(out, path);
}

} // namespace

void writeMeshPly(const TriangleMesh& mesh, const std::filesystem::path& path) {
  PlyElement vertex{"vertex", int64_t(mesh.vertices.size()), {}, {}};
  std::vector<double> x, y, z;
  x.reserve(mesh.vertices.size());
  y.reserve(mesh.vertices.size());
  z.reserve(mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices) {
    x.push_back(v.x());
    y.push_back(v.y());
    z.push_back(v.z());
  }
  vertex.properties = {{"x", std::move(x)}, {"y", std::move(y)}, {"z", std::move(z)}};
  PlyElement face{"face", int64_t(mesh.triangles.size()), {}, mesh.triangles};
  writePly({{std::string("accrete ") + kVersion + " model in platform coordinates (mm)"},
            {std::move(vertex), std::move(face)}},
           path);
}

void writeVoxelsPly(const VoxelGrid& grid, const std::filesystem::path& path,
                    const Decomposition* decomposition) {
  const size_t n = grid.voxels.size();
  std::vector<float> x(n), y(n), z(n);
  std::vector<int32_t> i(n), j(n), k(n);
  std::vector<uint8_t> boundary(n), interior(n);
  for (size_t v = 0; v < n; ++v) {
    const Eigen::Vector3d c = grid.center(int32_t(v));
    x[v] = float(c.x());
    y[v] = float(c.y());
    z[v] = float(c.z());
    i[v] = grid.voxels[v].x();
    j[v] = grid.voxels[v].y();
    k[v] = grid.voxels[v].z();
    boundary[v] = (grid.flags[v] & VoxelGrid::Boundary) ? 1 : 0;
    interior[v] = (grid.flags[v] & VoxelGrid::Interior) ? 1 : 0;
  }
  PlyElement vertex{"vertex", int64_t(n), {}, {}};
  vertex.properties = {{"x", std::move(x)},
                       {"y", std::move(y)},
                       {"z", std::move(z)},
                       {"i", std::move(i)},
                       {"j", std::move(j)},
                       {"k", std::move(k)},
                       {"boundary", std::move(boundary)},
                       {"interior", std::move(interior)}};
  if (decomposition) {
    // G (0 for a missed voxel), F~, and the flags of §4.3 and Fig. 14c.
    const GrowingField& g = decomposition->growing;
    std::vector<uint8_t> missed(n), shadowed(n), support(n);
    for (size_t v = 0; v < n; ++v) {
      missed[v] = g.layer[v] == 0 ? 1 : 0;
      shadowed[v] = g.shadowed[v];
      support[v] = (grid.flags[v] & VoxelGrid::Support) ? 1 : 0;
    }
    vertex.properties.push_back({"layer", g.layer});
    vertex.properties.push_back({"peel", decomposition->peeling.inverse});
    vertex.properties.push_back({"missed", std::move(missed)});
    vertex.properties.push_back({"shadowed", std::move(shadowed)});
    vertex.properties.push_back({"support", std::move(support)});
  }
  // The grid itself, so that the file alone rebuilds the cells: centre = origin + w (ijk + 1/2).
  PlyFile ply{{std::string("accrete ") + kVersion + " voxels (centres in mm)",
               "voxel_width " + exact(grid.width),
               "origin " + exact(grid.origin.x()) + " " + exact(grid.origin.y()) + " " +
                   exact(grid.origin.z()),
               "grid " + std::to_string(grid.dims.x()) + " " + std::to_string(grid.dims.y()) + " " +
                   std::to_string(grid.dims.z())},
              {std::move(vertex)}};
  writePly(ply, path);
}

void writeLayersPly(const WorkingSurfaces& surfaces, const std::filesystem::path& path) {
  std::vector<double> x, y, z;
  std::vector<std::array<int32_t, 3>> triangles;
  std::vector<int32_t> layer, region;
  std::vector<uint8_t> support;
  bool supported = false;
  for (const WorkingSurface& s : surfaces.layers)
    supported |= !s.support.empty();
  for (const WorkingSurface& s : surfaces.layers) {
    const int32_t base = int32_t(x.size());
    for (const Eigen::Vector3d& v : s.mesh.vertices) {
      x.push_back(v.x());
      y.push_back(v.y());
      z.push_back(v.z());
    }
    for (size_t t = 0; t < s.mesh.triangles.size(); ++t) {
      const auto& f = s.mesh.triangles[t];
      triangles.push_back({f[0] + base, f[1] + base, f[2] + base});
      layer.push_back(s.index);
      region.push_back(s.region[t]);
      if (supported)
        support.push_back(uint8_t(s.isSupport(int32_t(t))));
    }
  }
  PlyElement vertex{"vertex", int64_t(x.size()), {}, {}};
  vertex.properties = {{"x", std::move(x)}, {"y", std::move(y)}, {"z", std::move(z)}};
  PlyElement face{"face", int64_t(triangles.size()), {}, std::move(triangles)};
  face.properties = {{"layer", std::move(layer)}, {"region", std::move(region)}};
  // Only a plan with supports has the column (support = 1: over support voxels).
  if (supported)
    face.properties.push_back({"support", std::move(support)});
  writePly({{std::string("accrete ") + kVersion + " working surfaces S_i (mm); face layer = i"},
            {std::move(vertex), std::move(face)}},
           path);
}

void writeToolpathsCsv(const Toolpaths& toolpaths, std::ostream& out) {
  out << "layer,region,path,x,y,z,tx,ty,tz,extrusion_mm,thickness_mm,role\n";
  char line[256];
  for (const Toolpath& p : toolpaths.paths)
    for (size_t i = 0; i < p.points.size(); ++i) {
      // Extrusion along the segment that ends here, in mm of nominal bead; none at a path's
      // first point (a jump).
      const double e = p.extrusionInto(i, toolpaths.layerHeight);
      const double thickness = i < p.thickness.size() ? p.thickness[i] : toolpaths.layerHeight;
      const Eigen::Vector3d& q = p.points[i];
      const Eigen::Vector3d& t = p.directions[i];
      std::snprintf(line, sizeof line, "%d,%d,%d,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%.4f,%.4f,%s\n",
                    p.layer, p.region, p.path, q.x(), q.y(), q.z(), t.x(), t.y(), t.z(), e,
                    thickness, roleName(p.kind));
      out << line;
    }
}

void writeToolpathsCsv(const Toolpaths& toolpaths, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  writeToolpathsCsv(toolpaths, out);
  finishWriting(out, path);
}

void writeJointsCsv(const RobotPlan& robot, std::ostream& out) {
  out << "sample,q1,q2,q3,q4,q5,q6,extruding\n";
  char line[256];
  for (size_t n = 0; n < robot.joints.size(); ++n) {
    const JointVector& q = robot.joints[n];
    std::snprintf(line, sizeof line, "%lld,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%d\n",
                  static_cast<long long>(robot.sample[n]), q[0], q[1], q[2], q[3], q[4], q[5],
                  int(robot.extruding[n]));
    out << line;
  }
}

void writeJointsCsv(const RobotPlan& robot, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  writeJointsCsv(robot, out);
  finishWriting(out, path);
}

void writeUrScript(const RobotPlan& robot, const RobotOptions& options, std::ostream& out) {
  char line[320];
  const int io = options.extrusionOutput;
  const bool analog = options.flowControl == FlowControl::Analog;
  const double fullScale = analogFullScale(options);
  out << "# accrete " << kVersion << ": " << robot.joints.size()
      << " UR5 configurations; the extruder runs while standard digital output " << io
      << " is on.\n";
  if (analog)
    out << "# Extruding moves at " << options.printFeed << " mm/s along the path; standard analog "
        << "output " << options.extruderAnalogOutput << " sets the extruder's rate, " << fullScale
        << " mm/s of nominal bead at 1.0.\n";
  else
    out << "# The extruder runs at " << options.printFeed
        << " mm/s of nominal bead; each extruding "
        << "move takes as long as its segment's extrusion needs.\n";
  out << "# Moves between paths at v = " << options.jointSpeed << " rad/s: the head retracts "
      << options.travelClearance << " mm along the printing direction, crosses clear of the "
      << "part and approaches the next path along its own (the moves marked # travel).\n";
  out << "def accrete_print():\n";
  std::snprintf(line, sizeof line, "  set_standard_digital_out(%d, False)\n", io);
  out << line;
  bool on = false;
  std::string level; // the analog output's value as last written
  for (size_t n = 0; n < robot.joints.size(); ++n) {
    const JointVector& q = robot.joints[n];
    const bool extruding = robot.extruding[n] != 0;
    if (extruding && analog) {
      const double seconds = printingMoveSeconds(robot, options, n);
      char value[32];
      const double laid =
          n < robot.segmentExtrusion.size() ? robot.segmentExtrusion[n] : robot.segmentLength[n];
      std::snprintf(value, sizeof value, "%.4f", std::clamp(laid / seconds / fullScale, 0.0, 1.0));
      if (value != level) {
        std::snprintf(line, sizeof line, "  set_standard_analog_out(%d, %s)\n",
                      options.extruderAnalogOutput, value);
        out << line;
        level = value;
      }
    }
    if (extruding != on) {
      std::snprintf(line, sizeof line, "  set_standard_digital_out(%d, %s)\n", io,
                    extruding ? "True" : "False");
      out << line;
      on = extruding;
    }
    // A travel's retract, crossing and approach, marked as such: a waypoint may pass where a
    // later sample lies.
    if (!extruding && n < robot.travel.size())
      for (const JointVector& w : robot.travel[n]) {
        std::snprintf(
            line, sizeof line,
            "  movej([%.6f, %.6f, %.6f, %.6f, %.6f, %.6f], a=%.3f, v=%.3f, r=0)  # travel\n", w[0],
            w[1], w[2], w[3], w[4], w[5], options.jointAcceleration, options.jointSpeed);
        out << line;
      }
    // Blend through the samples of a path (0.2 mm), stop where the extruder switches.
    const bool nextSwitches =
        n + 1 == robot.joints.size() || (robot.extruding[n + 1] != 0) != extruding;
    const double blend = extruding && !nextSwitches ? 0.0002 : 0.0;
    if (extruding) {
      // The pieces of the move first, each its share of the time, blended through.
      const std::vector<JointVector>* pieces = n < robot.along.size() ? &robot.along[n] : nullptr;
      const double share = 1.0 / double(1 + (pieces ? pieces->size() : 0));
      const double seconds = printingMoveSeconds(robot, options, n) * share;
      if (pieces)
        for (const JointVector& w : *pieces) {
          std::snprintf(
              line, sizeof line,
              "  movej([%.6f, %.6f, %.6f, %.6f, %.6f, %.6f], t=%.6f, r=0.0002)  # along\n", w[0],
              w[1], w[2], w[3], w[4], w[5], seconds);
          out << line;
        }
      std::snprintf(line, sizeof line,
                    "  movej([%.6f, %.6f, %.6f, %.6f, %.6f, %.6f], t=%.6f, r=%.4f)\n", q[0], q[1],
                    q[2], q[3], q[4], q[5], seconds, blend);
    } else {
      std::snprintf(line, sizeof line,
                    "  movej([%.6f, %.6f, %.6f, %.6f, %.6f, %.6f], a=%.3f, v=%.3f, r=0)\n", q[0],
                    q[1], q[2], q[3], q[4], q[5], options.jointAcceleration, options.jointSpeed);
    }
    out << line;
  }
  std::snprintf(line, sizeof line, "  set_standard_digital_out(%d, False)\nend\naccrete_print()\n",
                io);
  out << line;
}

void writeUrScript(const RobotPlan& robot, const RobotOptions& options,
                   const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  writeUrScript(robot, options, out);
  finishWriting(out, path);
}

GcodeOptions gcodeOptionsOf(const Plan& plan) {
  GcodeOptions o = plan.options.gcode;
  const CellModel cell = robotCellModel(plan.plate(), plan.options.robot.cell);
  const PrintHead head = PrintHead::of(plan.options.toolpaths.nozzle, plan.toolpaths.pathWidth);
  o.headWithin = [cell, head](const Eigen::Vector3d& tip, const Eigen::Vector3d& axis,
                              double margin) {
    return cell.headInto(head, tip, axis, margin) != nullptr;
  };
  const std::array<double, 3> reaches = head.reaches();
  o.headReach = *std::max_element(reaches.begin(), reaches.end());
  // The beads as the tool-paths lay them; a contact as the verification takes it (0.05 mm deep,
  // VerifyOptions::contactTolerance, which lies above this stage), less 5 microns for what the
  // program's rounding could add (its numbers keep 1e-4 mm and degrees).
  constexpr double tolerance = 0.045;
  auto material = std::make_shared<const Material>(buildMaterial(
      materialRows(plan.toolpaths), plan.toolpaths.pathWidth, plan.toolpaths.layerHeight));
  o.headIntoPart = [material,
                    head](const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& poses,
                          int64_t before) {
    std::vector<HeadPose> run;
    for (const auto& [tip, axis] : poses)
      run.push_back({tip, axis, int32_t(before)});
    for (const std::optional<double>& into :
         headRunIntoBeads(*material, head, run, tolerance, true))
      if (into)
        return true;
    return false;
  };
  return o;
}

GcodeStats writePrintGcode(const Toolpaths& toolpaths, const GcodeOptions& options,
                           std::ostream& out, const Platform* plate) {
  std::vector<GcodeSample> samples;
  for (const Toolpath& p : toolpaths.paths)
    for (size_t i = 0; i < p.points.size(); ++i)
      samples.push_back(
          {p.points[i], p.directions[i], p.extrusionInto(i, toolpaths.layerHeight), i == 0});
  GcodeOptions o = options;
  if (plate)
    for (const Eigen::Vector2d& p : plate->outline)
      for (double z : {0.0, -plate->thickness})
        o.keepClear.emplace_back(p.x(), p.y(), z);
  if (o.header.empty())
    o.header = std::string("accrete ") + kVersion + ": " + std::to_string(toolpaths.paths.size()) +
               " paths for a 5-axis table printer";
  return writeTableGcode(out, samples, o);
}

GcodeStats writePrintGcode(const Toolpaths& toolpaths, const GcodeOptions& options,
                           const std::filesystem::path& path, const Platform* plate) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  const GcodeStats stats = writePrintGcode(toolpaths, options, out, plate);
  finishWriting(out, path);
  return stats;
}

GcodeStats writePlanOutputs(const Plan& plan, const std::filesystem::path& folder,
                            Progress* progress) {
  if (progress)
    progress->beginStage("write");
  resetPeakMemory();
  Stopwatch clock;
  writeMeshPly(plan.model.mesh, folder / "model.ply");
  reportProgress(progress, 0.3);
  writeVoxelsPly(plan.decomposition.grid, folder / "voxels.ply", &plan.decomposition);
  writeLayersPly(plan.surfaces, folder / "layers.ply");
  writeToolpathsCsv(plan.toolpaths, folder / "toolpaths.csv");
  reportProgress(progress, 0.7);
  writeJointsCsv(plan.robot, folder / "joints.csv");
  writeUrScript(plan.robot, plan.options.robot, folder / "robot.script");
  const GcodeStats gcode =
      writePrintGcode(plan.toolpaths, gcodeOptionsOf(plan), folder / "print.gcode", &plan.plate());
  reportProgress(progress, 0.9);

  nlohmann::ordered_json report = makeReport(plan);
  report["gcode"] = gcodeReport(gcode, plan.options.gcode);
  const double seconds = clock.seconds();
  const double peak = std::max(plan.peakMemoryMb, peakMemoryMb());
  report["stages"]["write"] = {{"seconds", seconds}, {"peak_rss_mb", peakMemoryMb()}};
  report["peak_rss_mb"] = peak;
  report["seconds_total"] = plan.secondsTotal + seconds;
  writeText(formatJson(report), folder / "report.json");
  if (progress)
    progress->endStage();
  return gcode;
}

std::vector<Toolpath> readToolpathsCsv(const std::filesystem::path& path, double layerHeight) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error("cannot open", path.string());
  std::vector<Toolpath> out;
  std::string line;
  std::getline(in, line);
  if (line.rfind("layer,region,path,x,y,z,tx,ty,tz", 0) != 0)
    throw Error("not a toolpaths.csv (unexpected header)", path.string());
  const bool thick = line.find(",thickness_mm,role") != std::string::npos;
  for (int64_t row = 2; std::getline(in, line); ++row) {
    if (line.empty())
      continue;
    int layer = 0, region = 0, index = 0, used = 0;
    double v[8] = {0, 0, 0, 0, 0, 0, 0, layerHeight};
    const int fields =
        thick ? std::sscanf(line.c_str(), "%d,%d,%d,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%n", &layer,
                            &region, &index, &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &v[7],
                            &used)
              : std::sscanf(line.c_str(), "%d,%d,%d,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &layer, &region,
                            &index, &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6]);
    std::optional<PassKind> role = PassKind::Spiral;
    if (thick && fields == 11) {
      std::string name = line.substr(size_t(used));
      if (!name.empty() && name.back() == '\r')
        name.pop_back();
      role = parseRole(name);
    }
    if (fields != (thick ? 11 : 10) || !role)
      throw Error("line " + std::to_string(row) +
                      (thick ? " is not eleven numbers and a role" : " is not ten numbers"),
                  path.string());
    if (out.empty() || out.back().layer != layer || out.back().path != index) {
      Toolpath& p = out.emplace_back();
      p.layer = layer;
      p.region = region;
      p.path = index;
      p.kind = *role;
    }
    Toolpath& p = out.back();
    p.points.emplace_back(v[0], v[1], v[2]);
    p.directions.emplace_back(v[3], v[4], v[5]);
    if (thick)
      p.thickness.push_back(v[7]);
    // The bead's width back from the extrusion over the segment that ends here.
    const double length = p.points.size() > 1 ? (p.points.back() - p.points.end()[-2]).norm() : 0;
    const double space = thick && layerHeight > 0.0 && p.thickness.size() > 1
                             ? 0.5 * (p.thickness.end()[-2] + v[7]) / layerHeight
                             : 1.0;
    p.flow.push_back(length > 1e-6 ? std::clamp(v[6] / (length * space), 0.0, 1.0) : 1.0);
    if (p.flow.size() == 2)
      p.flow[0] = p.flow[1];
  }
  return out;
}

void readVoxelsPly(const std::filesystem::path& voxelPath, VoxelGrid& grid,
                   std::vector<int32_t>* layers, std::vector<int32_t>* peels,
                   std::vector<uint8_t>* shadows) {
  const std::string voxelName = voxelPath.string();
  const PlyFile voxels = readPly(voxelPath);
  grid = VoxelGrid();
  VoxelGrid& g = grid;
  bool haveWidth = false, haveOrigin = false, haveGrid = false;
  for (const std::string& c : voxels.comments) {
    std::istringstream words(c);
    std::string key;
    words >> key;
    if (key == "voxel_width")
      haveWidth = static_cast<bool>(words >> g.width);
    else if (key == "origin")
      haveOrigin = static_cast<bool>(words >> g.origin.x() >> g.origin.y() >> g.origin.z());
    else if (key == "grid")
      haveGrid = static_cast<bool>(words >> g.dims.x() >> g.dims.y() >> g.dims.z());
  }
  const PlyElement* cells = voxels.find("vertex");
  if (!haveWidth || !haveOrigin || !haveGrid || !cells || !(g.width > 0.0) ||
      (g.dims.array() <= 0).any())
    throw Error("voxels.ply lacks its grid description", voxelName);
  // The cells are looked up in a dense array: a grid far larger than its voxels need is not one
  // we wrote (the planner refuses grids over ten times its voxel limit; a part fills far more
  // than 1/4096 of its box), and is refused before it is allocated.
  // (A header may claim any count for an element without properties: no product of it.)
  constexpr int64_t kMostCells = 200'000'000;
  const int64_t most = cells->count >= kMostCells / 4096
                           ? kMostCells
                           : std::max<int64_t>(16'000'000, 4096 * cells->count);
  if ((g.dims.array() > (1 << 20)).any() || g.cellCount() > most)
    throw Error("voxels.ply's grid is far larger than its voxels", voxelName);
  const auto i = plyColumnAsDouble(*cells, "i", voxelName);
  const auto j = plyColumnAsDouble(*cells, "j", voxelName);
  const auto k = plyColumnAsDouble(*cells, "k", voxelName);
  const auto boundary = plyColumnAsDouble(*cells, "boundary", voxelName);
  const auto interior = plyColumnAsDouble(*cells, "interior", voxelName);
  const auto layer = plyColumnAsDouble(*cells, "layer", voxelName);
  const auto peel = plyColumnAsDouble(*cells, "peel", voxelName);
  const auto shadowed = plyColumnAsDouble(*cells, "shadowed", voxelName);
  const auto support = plyColumnAsDouble(*cells, "support", voxelName);
  g.cellToVoxel.assign(size_t(g.cellCount()), -1);
  for (size_t v = 0; v < i.size(); ++v) {
    const Eigen::Vector3d cell(i[v], j[v], k[v]);
    // Compared as doubles first: a cell index beyond int's range has no int to be.
    const bool inside =
        (cell.array() >= 0.0).all() && (cell.array() < g.dims.cast<double>().array()).all();
    const Eigen::Vector3i c = inside ? cell.cast<int>() : Eigen::Vector3i(-1, -1, -1);
    if (!inside || g.cellToVoxel[g.linearIndex(c)] >= 0)
      throw Error("voxel " + std::to_string(v) + " lies outside the grid or repeats a cell",
                  voxelName);
    g.cellToVoxel[g.linearIndex(c)] = int32_t(v);
    g.voxels.push_back(c);
    g.flags.push_back(uint8_t((boundary[v] != 0 ? VoxelGrid::Boundary : 0) |
                              (interior[v] != 0 ? VoxelGrid::Interior : 0) |
                              (support[v] != 0 ? VoxelGrid::Support : 0)));
    if (layers)
      layers->push_back(int32Of(layer[v], "a voxel's layer", voxelName));
    if (peels)
      peels->push_back(int32Of(peel[v], "a voxel's peel", voxelName));
    if (shadows)
      shadows->push_back(uint8_t(shadowed[v] != 0));
  }
}

std::vector<WorkingSurface> readLayersPly(const std::filesystem::path& layersPath) {
  std::vector<WorkingSurface> layers;
  const std::string layersName = layersPath.string();
  const PlyFile ply = readPly(layersPath);
  const PlyElement* v = ply.find("vertex");
  const PlyElement* f = ply.find("face");
  if (!v || !f)
    throw Error("layers.ply has no mesh", layersName);
  const auto x = plyColumnAsDouble(*v, "x", layersName);
  const auto y = plyColumnAsDouble(*v, "y", layersName);
  const auto z = plyColumnAsDouble(*v, "z", layersName);
  const std::vector<double> layer =
      f->count > 0 ? plyColumnAsDouble(*f, "layer", layersName) : std::vector<double>();
  const std::vector<double> region =
      f->count > 0 ? plyColumnAsDouble(*f, "region", layersName) : std::vector<double>();
  bool supported = false;
  for (const PlyProperty& p : f->properties)
    supported |= p.name == "support";
  const std::vector<double> support =
      supported ? plyColumnAsDouble(*f, "support", layersName) : std::vector<double>();
  std::map<int32_t, size_t> slot;
  // Each vertex is written with one layer; one that another layer's faces use too (not a file
  // we wrote, but readable) is copied into that layer.
  std::vector<int32_t> local(x.size(), -1);
  std::vector<size_t> owner(x.size(), std::numeric_limits<size_t>::max()); // a slot of layers
  for (size_t t = 0; t < f->triangles.size(); ++t) {
    const int32_t i = int32Of(layer[t], "a face's layer", layersName);
    const int32_t r = int32Of(region[t], "a face's region", layersName);
    // Regions are numbered from 0 within a layer, each with a face at least.
    if (r < 0 || size_t(r) >= f->triangles.size())
      throw Error("a face's region is not one of its layer's", layersName);
    auto [it, inserted] = slot.try_emplace(i, layers.size());
    if (inserted) {
      layers.emplace_back();
      layers.back().index = i;
    }
    WorkingSurface& s = layers[it->second];
    std::array<int32_t, 3> tri;
    for (int c = 0; c < 3; ++c) {
      const int32_t g = f->triangles[t][c];
      if (g < 0 || size_t(g) >= x.size())
        throw Error("triangle refers to a vertex that does not exist", layersName);
      if (owner[size_t(g)] != it->second) {
        local[size_t(g)] = int32_t(s.mesh.vertices.size());
        owner[size_t(g)] = it->second;
        s.mesh.vertices.emplace_back(x[size_t(g)], y[size_t(g)], z[size_t(g)]);
      }
      tri[size_t(c)] = local[size_t(g)];
    }
    s.mesh.triangles.push_back(tri);
    s.region.push_back(r);
    if (supported)
      s.support.push_back(uint8_t(support[t] != 0.0));
  }
  for (WorkingSurface& s : layers) {
    s.regions = s.region.empty() ? 0 : 1 + *std::max_element(s.region.begin(), s.region.end());
    if (std::find(s.support.begin(), s.support.end(), 1) == s.support.end())
      s.support.clear();
  }
  return layers;
}

Platform platformFromReport(const nlohmann::json& report) {
  const nlohmann::json& p = report.at("platform");
  Platform platform;
  for (const auto& q : p.at("outline_mm"))
    platform.outline.emplace_back(q.at(0).get<double>(), q.at(1).get<double>());
  platform.thickness = p.at("thickness_mm").get<double>();
  platform.automatic = p.at("automatic").get<bool>();
  platform.margin = p.at("margin_mm").get<double>();
  return platform;
}

RobotCell cellFromReport(const nlohmann::json& report, Eigen::Isometry3d& flangeToPart) {
  const nlohmann::json& c = report.at("robot").at("cell");
  auto vec = [](const nlohmann::json& v) {
    return Eigen::Vector3d(v.at(0).get<double>(), v.at(1).get<double>(), v.at(2).get<double>());
  };
  auto pose = [](const nlohmann::json& m) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j)
        t.matrix()(i, j) = m.at(i).at(j).get<double>();
    return t;
  };
  RobotCell cell;
  if (c.contains("dh_mm")) { // reports of earlier versions hold the standard UR5 alone
    const nlohmann::json& dh = c.at("dh_mm");
    cell.arm.d1 = dh.at("d1").get<double>();
    cell.arm.a2 = dh.at("a2").get<double>();
    cell.arm.a3 = dh.at("a3").get<double>();
    cell.arm.d4 = dh.at("d4").get<double>();
    cell.arm.d5 = dh.at("d5").get<double>();
    cell.arm.d6 = dh.at("d6").get<double>();
    for (int j = 0; j < 6; ++j) {
      cell.arm.lower[j] = c.at("joint_lower_rad").at(size_t(j)).get<double>();
      cell.arm.upper[j] = c.at("joint_upper_rad").at(size_t(j)).get<double>();
    }
    cell.arm.shoulderOffset = c.at("shoulder_offset_mm").get<double>();
    cell.arm.forearmOffset = c.at("forearm_offset_mm").get<double>();
    for (size_t k = 0; k < cell.arm.capsuleRadii.size(); ++k)
      cell.arm.capsuleRadii[k] = c.at("capsule_radii_mm").at(k).get<double>();
  }
  cell.base = pose(c.at("base"));
  cell.nozzleTip = vec(c.at("nozzle_tip_mm"));
  cell.nozzleAxis = vec(c.at("nozzle_axis"));
  cell.adapter.offset = c.at("platform_offset_mm").get<double>();
  cell.adapter.radius = c.at("adapter_radius_mm").get<double>();
  cell.tableZ = c.at("table_z_mm").get<double>();
  cell.clearance = c.at("clearance_mm").get<double>();
  flangeToPart = pose(c.at("flange_to_part"));
  return cell;
}

PlanFolder readPlanFolder(const std::filesystem::path& folder) {
  PlanFolder out;
  const std::filesystem::path reportPath = folder / "report.json";
  {
    std::ifstream in(reportPath);
    if (!in)
      throw Error("not an accrete output folder (no report.json)", folder.string());
    try {
      out.report = nlohmann::json::parse(in);
      out.platform = platformFromReport(out.report);
    } catch (const nlohmann::json::exception& e) {
      throw Error(std::string("malformed report: ") + e.what(), reportPath.string());
    }
  }

  const std::filesystem::path modelPath = folder / "model.ply";
  const PlyFile model = readPly(modelPath);
  const PlyElement* vertex = model.find("vertex");
  const PlyElement* face = model.find("face");
  if (!vertex || !face || face->triangles.size() != size_t(face->count))
    throw Error("model.ply has no triangle mesh", modelPath.string());
  {
    const auto x = plyColumnAsDouble(*vertex, "x", modelPath.string());
    const auto y = plyColumnAsDouble(*vertex, "y", modelPath.string());
    const auto z = plyColumnAsDouble(*vertex, "z", modelPath.string());
    for (size_t v = 0; v < x.size(); ++v)
      out.mesh.vertices.emplace_back(x[v], y[v], z[v]);
    out.mesh.triangles = face->triangles;
    for (const auto& t : out.mesh.triangles)
      for (int32_t c : t)
        if (c < 0 || size_t(c) >= x.size())
          throw Error("triangle refers to a vertex that does not exist", modelPath.string());
  }

  readVoxelsPly(folder / "voxels.ply", out.voxels, &out.layer, &out.peel, &out.shadowed);
  const std::filesystem::path layersPath = folder / "layers.ply";
  if (std::filesystem::exists(layersPath))
    out.layers = readLayersPly(layersPath);
  const std::filesystem::path toolpathsPath = folder / "toolpaths.csv";
  if (std::filesystem::exists(toolpathsPath))
    out.toolpaths = readToolpathsCsv(
        toolpathsPath,
        out.report.contains("options") ? out.report["options"].value("layer_height_mm", 0.0) : 0.0);
  const std::filesystem::path jointsPath = folder / "joints.csv";
  if (std::filesystem::exists(jointsPath))
    out.robot = readJointsCsv(jointsPath);
  if (out.report.contains("robot")) {
    try {
      out.cell = cellFromReport(out.report, out.flangeToPart);
    } catch (const nlohmann::json::exception& e) {
      throw Error(std::string("malformed report: ") + e.what(), reportPath.string());
    }
  }
  return out;
}

JointRows readJointsCsv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error("cannot open", path.string());
  return readJointsCsv(in, path.string());
}

JointRows readJointsCsv(std::istream& in, const std::string& name) {
  JointRows out;
  std::string line;
  std::getline(in, line);
  if (line != "sample,q1,q2,q3,q4,q5,q6,extruding")
    throw Error("not a joints.csv (unexpected header)", name);
  for (int64_t row = 2; std::getline(in, line); ++row) {
    if (line.empty())
      continue;
    // sample, six angles, extruding: by from_chars, which reads no locale.
    const char* at = line.data();
    const char* end = line.data() + line.size();
    if (end > at && end[-1] == '\r')
      --end;
    auto next = [&](auto& value, bool last) {
      const auto [ptr, ec] = std::from_chars(at, end, value);
      const bool ok =
          ec == std::errc() && ptr != at && (last ? ptr == end : ptr < end && *ptr == ',');
      at = ok && !last ? ptr + 1 : ptr;
      return ok;
    };
    long long sample = 0;
    int extruding = 0;
    double q[6];
    bool ok = next(sample, false);
    for (int k = 0; k < 6 && ok; ++k)
      ok = next(q[k], false) && std::isfinite(q[k]);
    if (!(ok && next(extruding, true)) || (extruding != 0 && extruding != 1))
      throw Error("line " + std::to_string(row) + " is not a sample, six angles and 0 or 1", name);
    out.sample.push_back(sample);
    out.joints.push_back((JointVector() << q[0], q[1], q[2], q[3], q[4], q[5]).finished());
    out.extruding.push_back(uint8_t(extruding));
  }
  return out;
}

} // namespace accrete::core
