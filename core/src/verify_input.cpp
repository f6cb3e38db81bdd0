// What verify reads: a plan folder's files, or a plan in memory through the same writers and
// readers.
#include "accrete/core/verify.h"

#include "accrete/core/errors.h"
#include "accrete/core/plan.h"
#include "accrete/core/plan_io.h"
#include "accrete/core/ply.h"
#include "accrete/core/report.h"

#include <tbb/task_group.h>

#include <charconv>
#include <cmath>
#include <exception>
#include <fstream>
#include <sstream>

namespace accrete::core {

namespace {

// The layer of every face (the order of the faces does not matter to the checks).
std::vector<int32_t> surfaceLayersOf(const std::vector<WorkingSurface>& layers) {
  std::vector<int32_t> faces;
  for (const WorkingSurface& s : layers)
    faces.insert(faces.end(), s.mesh.triangles.size(), s.index);
  return faces;
}

// The next comma-separated field of `s` from `at` as a number; false at a malformed one.
template <class T>
bool field(std::string_view s, size_t& at, T& value, bool last = false) {
  const char* begin = s.data() + at;
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr == begin)
    return false;
  at = size_t(ptr - s.data());
  if (last)
    return at == s.size() || (at + 1 == s.size() && s[at] == '\r');
  if (at >= s.size() || s[at] != ',')
    return false;
  ++at;
  return true;
}

std::ifstream openFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error("cannot open", path.string());
  return in;
}

Eigen::Vector3d vec3(const nlohmann::json& v) {
  return {v.at(0).get<double>(), v.at(1).get<double>(), v.at(2).get<double>()};
}

// The machine's description and the plan's nominal sizes, from report.json.
void readReport(VerifyInput& in, const std::string& name) {
  const nlohmann::json& r = in.report;
  try {
    const nlohmann::json& o = r.at("options");
    in.layerHeight = o.at("layer_height_mm").get<double>();
    in.pathWidth = o.at("path_width_mm").get<double>();
    NozzleModel nozzle;
    nozzle.coneHalfAngleDeg = o.at("nozzle_cone_half_angle_deg").get<double>();
    nozzle.coneLength = o.at("nozzle_cone_length_mm").get<double>();
    nozzle.blockWidth = o.at("heater_block_mm").at(0).get<double>();
    nozzle.blockHeight = o.at("heater_block_mm").at(1).get<double>();
    nozzle.carriageLength = o.value("carriage_length_mm", nozzle.carriageLength);
    nozzle.clearance = o.value("nozzle_clearance_mm", nozzle.clearance);
    in.head = PrintHead::of(nozzle, in.pathWidth);

    in.platform = platformFromReport(r);
    in.plate = {in.platform.outline, -in.platform.thickness, 0.0};

    in.hasRobot = r.contains("robot") && r.at("robot").contains("cell");
    if (in.hasRobot) {
      const nlohmann::json& robot = r.at("robot");
      const nlohmann::json& c = robot.at("cell");
      in.cell = cellFromReport(r, in.flangeToPart);
      RobotCell& cell = in.cell;
      cell.nozzleAxis.normalize();
      if (c.contains("plate_outline_mm")) {
        in.plate.outline.clear();
        for (const auto& q : c.at("plate_outline_mm"))
          in.plate.outline.emplace_back(q.at(0).get<double>(), q.at(1).get<double>());
      }
      in.plate.zMin = -c.value("plate_thickness_mm", in.platform.thickness);
      in.jointStepLimitDeg = robot.value("joint_step_limit_deg", 0.0);
      if (robot.contains("extruder")) {
        in.extruderRate = robot.at("extruder").at("rate_mm_s").get<double>();
        in.extruderOutput = robot.at("extruder").at("output").get<int>();
        if (robot.at("extruder").contains("analog_output")) {
          in.extruderAnalogOutput = robot.at("extruder").at("analog_output").get<int>();
          in.extruderFullScale = robot.at("extruder").at("full_scale_rate_mm_s").get<double>();
          if (in.extruderAnalogOutput != 0 && in.extruderAnalogOutput != 1)
            throw Error("report's extruder analog output is not 0 or 1", name);
        }
      } else {
        in.extruderRate = robot.at("print_feed_mm_s").get<double>();
      }
    }

    in.hasGcode = r.contains("gcode");
    if (in.hasGcode) {
      const nlohmann::json& g = r.at("gcode");
      TableKinematics& k = in.gcodeOptions.kinematics;
      k.axes = g.at("axes").get<std::string>() == "BC" ? TableAxes::BC : TableAxes::AC;
      k.pivot = vec3(g.at("pivot_mm"));
      k.partOffset = vec3(g.at("part_offset_mm"));
      if (g.contains("tilt_limits_deg")) {
        k.minTiltDeg = g.at("tilt_limits_deg").at(0).get<double>();
        k.maxTiltDeg = g.at("tilt_limits_deg").at(1).get<double>();
      }
      in.gcodeOptions.extrusionLetter = g.at("extrusion_letter").get<std::string>().at(0);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("malformed report: ") + e.what(), name);
  } catch (const std::out_of_range& e) {
    throw Error(std::string("malformed report: ") + e.what(), name);
  }
  if (!(in.layerHeight > 0.0) || !(in.pathWidth > 0.0) || in.platform.outline.size() < 3)
    throw Error("report has no layer height, path width or platform", name);
}

} // namespace

std::vector<ToolpathRow> readToolpathRows(std::istream& in, const std::string& name) {
  std::vector<ToolpathRow> rows;
  std::string line;
  std::getline(in, line);
  if (line.rfind("layer,region,path,x,y,z,tx,ty,tz,extrusion_mm", 0) != 0)
    throw Error("not a toolpaths.csv (unexpected header)", name);
  const bool thick =
      line.rfind("layer,region,path,x,y,z,tx,ty,tz,extrusion_mm,thickness_mm,role", 0) == 0;
  const int numbers = thick ? 8 : 7;
  int32_t layer = -1, path = -1;
  for (int64_t number = 2; std::getline(in, line); ++number) {
    if (line.empty() || line == "\r")
      continue;
    ToolpathRow r;
    size_t at = 0;
    double v[8] = {};
    bool ok = field(line, at, r.layer) && field(line, at, r.region) && field(line, at, r.path);
    for (int k = 0; k < numbers && ok; ++k)
      ok = field(line, at, v[k], !thick && k == 6) && std::isfinite(v[k]);
    if (ok && thick) {
      r.thickness = v[7];
      r.role = line.substr(at);
      if (!r.role.empty() && r.role.back() == '\r')
        r.role.pop_back();
      ok = r.thickness >= 0.0 && parseRole(r.role).has_value();
    }
    if (!ok)
      throw Error("line " + std::to_string(number) +
                      (thick ? " is not three indices, eight numbers and a role"
                             : " is not three indices and seven numbers"),
                  name);
    r.point = {v[0], v[1], v[2]};
    r.direction = {v[3], v[4], v[5]};
    r.extrusion = v[6];
    if (!(r.direction.norm() > 0.5) || r.extrusion < 0.0)
      throw Error("line " + std::to_string(number) +
                      " has no printing direction or a negative extrusion",
                  name);
    r.direction.normalize();
    r.pathStart = r.layer != layer || r.path != path;
    layer = r.layer;
    path = r.path;
    rows.push_back(r);
  }
  return rows;
}

VerifyInput readVerifyInput(const std::filesystem::path& folder) {
  VerifyInput in;
  in.folder = folder.string();
  const std::filesystem::path reportPath = folder / "report.json";
  {
    std::ifstream file(reportPath);
    if (!file)
      throw Error("not an accrete output folder (no report.json)", folder.string());
    try {
      in.report = nlohmann::json::parse(file);
    } catch (const nlohmann::json::exception& e) {
      throw Error(std::string("malformed report: ") + e.what(), reportPath.string());
    }
  }
  readReport(in, reportPath.string());
  // The files are independent: read side by side; the first error (in this order) is thrown.
  std::exception_ptr errors[6];
  auto guarded = [&](int k, auto&& read) {
    return [&, k, read] {
      try {
        read();
      } catch (...) {
        errors[k] = std::current_exception();
      }
    };
  };
  tbb::task_group readers;
  readers.run(guarded(0, [&] {
    const std::filesystem::path p = folder / "toolpaths.csv";
    std::ifstream file = openFile(p);
    in.samples = readToolpathRows(file, p.string());
  }));
  readers.run(guarded(1, [&] { readVoxelsPly(folder / "voxels.ply", in.voxels, &in.voxelLayer); }));
  readers.run(guarded(2, [&] {
    // The layer of every face, and each layer's boundary (the flow's space ends there): one
    // read of the file, as the plan in memory gives them (surfaceLayersOf).
    if (const std::filesystem::path p = folder / "layers.ply"; std::filesystem::exists(p)) {
      const std::vector<WorkingSurface> layers = readLayersPly(p);
      in.surfaceLayers = surfaceLayersOf(layers);
      in.surfaceBoundary = boundaryEdges(layers);
      // The degenerate area is 1e-6 w^2; the layer height stands in for w (1.25 w by default,
      // so no smaller than the plan's own bound).
      in.surfaceFairness = measureFairness(layers, in.layerHeight);
    }
  }));
  readers.run(guarded(3, [&] {
    if (const std::filesystem::path p = folder / "joints.csv"; std::filesystem::exists(p))
      in.joints = readJointsCsv(p);
  }));
  readers.run(guarded(4, [&] {
    if (const std::filesystem::path p = folder / "robot.script"; std::filesystem::exists(p)) {
      std::ifstream file = openFile(p);
      in.script = readUrScript(file, p.string());
    }
  }));
  readers.run(guarded(5, [&] {
    if (const std::filesystem::path p = folder / "print.gcode"; std::filesystem::exists(p)) {
      std::ifstream file = openFile(p);
      try {
        in.gcode = readGcode(file, in.gcodeOptions);
      } catch (const Error& e) {
        throw Error(e.what(), p.string());
      }
    }
  }));
  readers.wait();
  for (const std::exception_ptr& e : errors)
    if (e)
      std::rethrow_exception(e);
  return in;
}

VerifyInput verifyInputOf(const Plan& plan) {
  VerifyInput in;
  in.folder = "(plan in memory)";
  std::ostringstream gcode;
  const GcodeStats stats =
      writePrintGcode(plan.toolpaths, gcodeOptionsOf(plan), gcode, &plan.plate());
  nlohmann::ordered_json report = makeReport(plan);
  report["gcode"] = gcodeReport(stats, plan.options.gcode);
  in.report = nlohmann::json::parse(formatJson(report));
  readReport(in, "report.json");
  {
    std::ostringstream text;
    writeToolpathsCsv(plan.toolpaths, text);
    std::istringstream back(text.str());
    in.samples = readToolpathRows(back, "toolpaths.csv");
  }
  {
    std::ostringstream text;
    writeJointsCsv(plan.robot, text);
    std::istringstream back(text.str());
    in.joints = readJointsCsv(back, "joints.csv");
  }
  {
    std::ostringstream text;
    writeUrScript(plan.robot, plan.options.robot, text);
    std::istringstream back(text.str());
    in.script = readUrScript(back, "robot.script");
  }
  {
    std::istringstream back(gcode.str());
    in.gcode = readGcode(back, in.gcodeOptions);
  }
  in.voxels = plan.decomposition.grid;
  in.voxelLayer = plan.decomposition.growing.layer;
  in.surfaceLayers = surfaceLayersOf(plan.surfaces.layers);
  in.surfaceBoundary = boundaryEdges(plan.surfaces.layers);
  in.surfaceFairness = measureFairness(plan.surfaces.layers, in.layerHeight);
  return in;
}

} // namespace accrete::core
