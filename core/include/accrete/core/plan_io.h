#pragma once

#include "accrete/core/mesh.h"
#include "accrete/core/plan.h"
#include "accrete/core/platform.h"
#include "accrete/core/voxel_grid.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <iosfwd>
#include <string>

namespace accrete::core {

// Writes a plan's outputs into `folder` (normally a StagingFolder's path):
//   report.json  the report (makeReport) with the write stage's own timing added
//   model.ply    the placed, validated mesh in platform coordinates
//   voxels.ply   voxel centres with their cell and attributes
//   layers.ply   the working surfaces
//   toolpaths.csv  every tool-path sample in printing order (writeToolpathsCsv)
//   joints.csv   the UR5 configuration of every reachable sample (writeJointsCsv)
//   robot.script the URScript program that runs them (writeUrScript)
//   print.gcode  the same plan for a 5-axis table printer (writePrintGcode)
// Returns what writing print.gcode found (the samples its table cannot reach among them).
GcodeStats writePlanOutputs(const Plan& plan, const std::filesystem::path& folder,
                            Progress* progress = nullptr);

void writeMeshPly(const TriangleMesh& mesh, const std::filesystem::path& path);
// Voxel centres and cells; with a decomposition of `grid`, also G ("layer", 0 for a missed
// voxel), F~ ("peel"), and the "missed", "shadowed" and "support" flags.
void writeVoxelsPly(const VoxelGrid& grid, const std::filesystem::path& path,
                    const Decomposition* decomposition = nullptr);

// All working surfaces in one mesh, the layer index and region of every face as properties.
void writeLayersPly(const WorkingSurfaces& surfaces, const std::filesystem::path& path);

// One row per sample: layer, region, path, x, y, z (mm), tx, ty, tz (unit printing
// orientation), extrusion_mm (length extruded on the segment ending there; 0 where a path
// starts, after a jump).
void writeToolpathsCsv(const Toolpaths& toolpaths, const std::filesystem::path& path);
void writeToolpathsCsv(const Toolpaths& toolpaths, std::ostream& out);

// One row per reachable sample: sample (index over all tool-path samples in order), q1..q6
// (radians), extruding (the move into it extrudes).
void writeJointsCsv(const RobotPlan& robot, const std::filesystem::path& path);
void writeJointsCsv(const RobotPlan& robot, std::ostream& out);

// A URScript program: joint moves through every configuration, the extruding ones timed by the
// path length at the print feed and blended, the extruder on a standard digital output.
void writeUrScript(const RobotPlan& robot, const RobotOptions& options,
                   const std::filesystem::path& path);
void writeUrScript(const RobotPlan& robot, const RobotOptions& options, std::ostream& out);

// The plan's G-code options: its own, with the head checked against the plate and adapter the
// layers grew from (the cell the orientations kept the head off, GcodeOptions::headMeets).
GcodeOptions gcodeOptionsOf(const Plan& plan);

// The tool-paths as G-code for a table-tilting 5-axis printer (table_gcode.h); the travels
// keep clear of `plate` too.
GcodeStats writePrintGcode(const Toolpaths& toolpaths, const GcodeOptions& options,
                           const std::filesystem::path& path, const Platform* plate = nullptr);
GcodeStats writePrintGcode(const Toolpaths& toolpaths, const GcodeOptions& options,
                           std::ostream& out, const Platform* plate = nullptr);

// joints.csv read back; throws Error naming the file and line at fault.
struct JointRows {
  std::vector<int64_t> sample;
  std::vector<JointVector> joints;
  std::vector<uint8_t> extruding;
};
JointRows readJointsCsv(const std::filesystem::path& path);
JointRows readJointsCsv(std::istream& in, const std::string& name);

// What `accrete render DIR` and the GUI read back from an output folder.
struct PlanFolder {
  nlohmann::json report;
  TriangleMesh mesh;
  Platform platform;
  VoxelGrid voxels;           // with any support voxels
  std::vector<int32_t> layer; // G per voxel, 0 for missed
  std::vector<int32_t> peel;  // F~ per voxel
  std::vector<uint8_t> shadowed;
  std::vector<WorkingSurface> layers; // from layers.ply (index, mesh and regions)
  std::vector<Toolpath> toolpaths;    // from toolpaths.csv, when the folder has it
  JointRows robot;                    // from joints.csv, when the folder has it
  RobotCell cell;                     // from the report's robot section, when it has one
  Eigen::Isometry3d flangeToPart = Eigen::Isometry3d::Identity();
};

// The platform, and the robot cell with the part frame in the flange frame, as report.json states
// them (makeReport); throw nlohmann::json::exception where the report lacks them.
Platform platformFromReport(const nlohmann::json& report);
RobotCell cellFromReport(const nlohmann::json& report, Eigen::Isometry3d& flangeToPart);

// Reads a toolpaths.csv back (paths split where layer or path changes); throws Error naming
// the file and line at fault.
// `layerHeight`: the report's, which the extrusion is counted in (0: the flows are not read
// back from it).
std::vector<Toolpath> readToolpathsCsv(const std::filesystem::path& path, double layerHeight = 0.0);

// voxels.ply read back: the grid, and G (layer), F~ (peel) and the shadowed flag per voxel where
// asked for; throws Error naming the file.
void readVoxelsPly(const std::filesystem::path& path, VoxelGrid& grid,
                   std::vector<int32_t>* layer = nullptr, std::vector<int32_t>* peel = nullptr,
                   std::vector<uint8_t>* shadowed = nullptr);

// layers.ply read back: a surface per layer index, with its regions; throws Error naming the file.
std::vector<WorkingSurface> readLayersPly(const std::filesystem::path& path);

// Reads report.json, model.ply and voxels.ply; throws Error naming the file at fault.
PlanFolder readPlanFolder(const std::filesystem::path& folder);

} // namespace accrete::core
