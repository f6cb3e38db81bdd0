#include "accrete/core/report.h"

#include "accrete/core/version.h"

#include <tbb/info.h>

#include <algorithm>
#include <string>

namespace accrete::core {

namespace {

nlohmann::ordered_json pointList(const std::vector<Eigen::Vector3d>& points) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const Eigen::Vector3d& p : points)
    list.push_back({p.x(), p.y(), p.z()});
  return list;
}

nlohmann::ordered_json optional(const std::optional<double>& value) {
  return value ? nlohmann::ordered_json(*value) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

void format(const nlohmann::ordered_json& j, int indent, std::string& out) {
  const std::string pad(size_t(indent + 2), ' ');
  if (j.is_object()) {
    if (j.empty()) {
      out += "{}";
      return;
    }
    out += "{\n";
    bool first = true;
    for (const auto& [key, value] : j.items()) {
      out += first ? "" : ",\n";
      first = false;
      out += pad;
      out += nlohmann::ordered_json(key).dump();
      out += ": ";
      format(value, indent + 2, out);
    }
    out += '\n';
    out.append(size_t(indent), ' ');
    out += '}';
  } else if (j.is_array()) {
    const bool flat =
        std::all_of(j.begin(), j.end(), [](const auto& e) { return e.is_primitive(); });
    if (flat) {
      out += '[';
      for (size_t i = 0; i < j.size(); ++i) {
        if (i > 0)
          out += ", ";
        out += j[i].dump();
      }
      out += ']';
      return;
    }
    out += "[\n";
    for (size_t i = 0; i < j.size(); ++i) {
      out += pad;
      format(j[i], indent + 2, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out.append(size_t(indent), ' ');
    out += ']';
  } else {
    out += j.dump();
  }
}

} // namespace

std::string formatJson(const nlohmann::ordered_json& json) {
  std::string out;
  format(json, 0, out);
  out += "\n";
  return out;
}

nlohmann::ordered_json optionsToJson(const PlanOptions& o) {
  nlohmann::ordered_json j;
  j["up"] = toString(o.load.up);
  j["scale"] = o.load.scale;
  j["scale_to_mm"] = optional(o.load.scaleTo);
  j["max_triangles"] = o.load.maxTriangles;
  j["repair"] = o.load.repair;
  j["repair_holes"] = o.load.repairOptions.maxHoleEdges;
  j["nozzle_mm"] = o.voxelize.nozzle;
  j["voxel_mm"] = o.voxelize.width();
  j["hollow_mm"] = optional(o.voxelize.hollow);
  j["max_voxels"] = o.voxelize.maxVoxels;
  j["pad_height_mm"] = o.voxelize.padHeight; // < 0: two layer heights
  if (o.platform.size)
    j["platform_mm"] = {o.platform.size->x(), o.platform.size->y()};
  else
    j["platform_mm"] = "auto";
  j["platform_margin_mm"] = o.platform.margin >= 0.0 ? o.platform.margin : o.voxelize.width();
  j["platform_thickness_mm"] = o.platform.thickness;
  const GrowOptions& g = o.decompose.grow;
  j["strategy"] = toString(g.strategy);
  j["shadow"] = toString(g.shadow);
  j["delta_f"] = g.deltaF;
  // Resolved like defaultEpsilon(): 0.625 w.
  j["epsilon_mm"] = g.epsilon >= 0.0 ? g.epsilon : 0.625 * o.voxelize.width();
  j["peel_epsilon_mm"] =
      o.decompose.peel.epsilon >= 0.0 ? o.decompose.peel.epsilon : 0.5 * o.voxelize.width();
  j["seed"] = g.seed;
  j["layer_height_mm"] = layerHeightOf(o);
  {
    const double h = layerHeightOf(o);
    const double bound = o.surfaces.maxLayerHeight;
    j["max_layer_height_mm"] = bound > 0.0 ? bound : bound < 0.0 ? 1.25 * h : 0.0;
    const double least = o.surfaces.minLayerHeight;
    j["min_layer_height_mm"] = least >= 0.0 ? least : 0.1 * h;
  }
  j["calibration"] = toString(o.surfaces.calibration);
  j["path_width_mm"] =
      o.toolpaths.pathWidth > 0.0 ? o.toolpaths.pathWidth : 1.25 * o.voxelize.width();
  j["sample_spacing_mm"] = o.toolpaths.sampleSpacing;
  j["geodesic"] = toString(o.toolpaths.geodesic);
  j["nozzle_cone_half_angle_deg"] = o.toolpaths.nozzle.coneHalfAngleDeg;
  j["nozzle_cone_length_mm"] = o.toolpaths.nozzle.coneLength;
  j["heater_block_mm"] = {o.toolpaths.nozzle.blockWidth, o.toolpaths.nozzle.blockHeight};
  j["carriage_length_mm"] = o.toolpaths.nozzle.carriageLength;
  // Material this near the tip, along the axis, is where the bead goes (NozzleModel::clearance).
  j["nozzle_clearance_mm"] = o.toolpaths.nozzle.clearance >= 0.0 ? o.toolpaths.nozzle.clearance
                                                                 : j["path_width_mm"].get<double>();
  j["contour"] = toString(o.surfaces.method);
  j["support_missed"] = o.decompose.supportMissed;
  j["bearing_skin"] = o.surfaces.bearingSkin;
  j["gap_fillers"] = o.surfaces.gapFillers;
  j["threads"] = o.threads > 0 ? o.threads : tbb::info::default_concurrency();
  return j;
}

nlohmann::ordered_json makeReport(const Plan& plan) {
  nlohmann::ordered_json r;
  r["accrete_version"] = kVersion;

  const Model& m = plan.model;
  nlohmann::ordered_json model;
  model["path"] = m.path.string();
  model["format"] = m.format;
  model["vertices"] = m.mesh.vertices.size();
  model["triangles"] = m.mesh.triangles.size();
  model["volume_mm3"] = m.volume;
  model["area_mm2"] = m.mesh.area();
  model["bbox_mm"] = vec(m.size);
  model["components"] = m.components;
  model["flipped_components"] = m.flippedComponents;
  model["file_vertices"] = m.fileVertices;
  model["dropped_triangles"] = m.droppedTriangles;
  nlohmann::ordered_json repair;
  if (m.repair.requested) {
    const MeshRepair& x = m.repair;
    repair = {{"needed", x.needed},
              {"summary", x.summary()},
              {"non_finite_faces", x.nonFiniteFaces},
              {"merged_vertices", x.mergedVertices},
              {"duplicate_faces", x.duplicateFaces},
              {"degenerate_faces", x.degenerateFaces},
              {"split_vertices", x.splitVertices},
              {"turned_faces", x.turnedFaces},
              {"loose_faces", x.looseFaces},
              {"holes_filled", x.holesFilled},
              {"hole_faces", x.holeFaces},
              {"holes_left", x.holesLeft},
              {"shells_united", x.shellsUnited},
              {"folds_mended", x.foldsRemoved}};
  }
  nlohmann::ordered_json placement = nlohmann::ordered_json::array();
  for (int row = 0; row < 4; ++row)
    placement.push_back({m.fileToPlatform(row, 0), m.fileToPlatform(row, 1),
                         m.fileToPlatform(row, 2), m.fileToPlatform(row, 3)});
  model["file_to_platform"] = placement;
  r["model"] = model;
  if (m.repair.requested)
    r["repair"] = repair;

  r["options"] = optionsToJson(plan.options);

  const VoxelGrid& g = plan.voxels;
  int64_t boundary = 0, pads = 0;
  for (uint8_t f : g.flags) {
    boundary += (f & VoxelGrid::Boundary) ? 1 : 0;
    pads += (f & VoxelGrid::Support) ? 1 : 0;
  }
  nlohmann::ordered_json voxels;
  voxels["width_mm"] = g.width;
  voxels["count"] = g.size();
  voxels["grid"] = {g.dims.x(), g.dims.y(), g.dims.z()};
  voxels["origin_mm"] = vec(g.origin);
  voxels["boundary"] = boundary;
  voxels["volume_mm3"] = double(g.size()) * g.width * g.width * g.width;
  voxels["pad_voxels"] = pads; // of them, the pads under low undersides (padCells)
  voxels["pad_volume_mm3"] = double(pads) * g.width * g.width * g.width;
  r["voxels"] = voxels;

  const Platform& p = plan.plate();
  nlohmann::ordered_json platform;
  platform["automatic"] = p.automatic;
  platform["margin_mm"] = p.margin;
  platform["thickness_mm"] = p.thickness;
  platform["area_mm2"] = p.area();
  nlohmann::ordered_json outline = nlohmann::ordered_json::array();
  for (const Eigen::Vector2d& q : p.outline)
    outline.push_back({q.x(), q.y()});
  platform["outline_mm"] = outline;
  r["platform"] = platform;

  const Decomposition& d = plan.decomposition;
  const GrowingField& grown = d.growing;
  nlohmann::ordered_json decomposition;
  decomposition["strategy"] = toString(grown.strategy); // the one grown with (options: asked)
  decomposition["ungoverned_layers_before_a_loss"] = grown.ungovernedLayers;
  decomposition["shadow"] = toString(plan.options.decompose.grow.shadow);
  decomposition["layers"] = grown.layers;
  decomposition["missed_voxels"] = grown.missed;
  decomposition["shadowed_voxels"] = grown.shadowedCount;
  decomposition["support_voxels"] = d.supportVoxels;
  decomposition["support_volume_mm3"] =
      double(d.supportVoxels) * d.grid.width * d.grid.width * d.grid.width;
  decomposition["support_columns_off_plate"] = d.supportColumnsOffPlate;
  decomposition["support_rounds"] = d.supportRounds;
  decomposition["missed_before_support"] = d.missedBeforeSupport;
  decomposition["shadow_checks"] = grown.shadowChecks;
  decomposition["shadow_hulls"] = grown.shadowHulls;
  decomposition["deferred"] = grown.deferred;
  decomposition["sacrificed"] = grown.sacrificed;
  decomposition["thresholds"] = grown.thresholds;
  decomposition["peel_sheets"] = d.peeling.sheets;
  decomposition["peel_kept_grounded"] = d.peeling.keptGrounded;
  decomposition["seconds"] = {{"peeling", d.secondsPeeling},
                              {"growing", d.secondsGrowing},
                              {"shadow", d.secondsShadow},
                              {"total", d.secondsTotal}};
  r["decomposition"] = decomposition;

  const WorkingSurfaces& s = plan.surfaces;
  nlohmann::ordered_json surfaces;
  surfaces["layers"] = s.layers.size();
  surfaces["regions"] = s.regions;
  surfaces["triangles"] = s.triangles;
  surfaces["fairness"] = {{"interior_edges", s.fairness.interiorEdges},
                          {"normal_change_p50_deg", s.fairness.p50Deg},
                          {"normal_change_p90_deg", s.fairness.p90Deg},
                          {"normal_change_p99_deg", s.fairness.p99Deg},
                          {"edges_over_30_deg", s.fairness.over30},
                          {"folded_edges", s.fairness.folded},
                          {"edges_over_150_deg", s.fairness.over150},
                          {"degenerate_triangles", s.fairness.degenerate},
                          {"regions", s.fairness.regions},
                          {"self_intersecting_regions", s.fairness.selfIntersecting}};
  surfaces["untrimmed_triangles"] = s.untrimmedTriangles;
  surfaces["slivers_removed"] = s.slivers;
  surfaces["creases_cut"] = s.creasesCut;
  surfaces["crossing_triangles_removed"] = s.crossingsRemoved;
  surfaces["trimmed_by_inside_test"] = s.trimFallbacks;
  surfaces["support_area_mm2"] = s.supportArea;
  surfaces["bearing_skin_voxels"] = s.bearingSkinVoxels;
  surfaces["isovalue_step"] = s.isovalueStep;
  surfaces["g_per_mm"] = s.rate.perMm;
  surfaces["g_per_voxel"] = s.rate.perVoxel;
  const LayerThickness& t = s.thickness;
  surfaces["max_layer_height_mm"] = s.maxLayerHeight;
  surfaces["min_layer_height_mm"] = s.minLayerHeight;
  surfaces["layers_thinned"] = s.layersThinned;
  surfaces["layers_at_min_height"] = s.layersAtMinimum;
  surfaces["unbounded_vertices"] = s.unboundedVertices;
  surfaces["unbounded_at_mm"] = pointList(s.unboundedAt);
  surfaces["gap_fillers"] = s.gapFillers;
  surfaces["gap_filler_area_mm2"] = s.gapFillerArea;
  surfaces["thickness_mm"] = {{"nominal", t.nominal}, {"max_allowed", t.maxAllowed},
                              {"mean", t.mean},       {"std", t.stddev},
                              {"p05", t.p05},         {"p95", t.p95}};
  surfaces["thickness_beyond_max"] = t.beyondMax;
  surfaces["thickness_ratio"] = t.ratio;
  surfaces["thickness_samples"] = t.samples;
  surfaces["thickness_histogram"] = {
      {"min_mm", t.histogramMin}, {"bin_mm", t.binWidth}, {"counts", t.histogram}};
  nlohmann::ordered_json perLayer = nlohmann::ordered_json::array();
  for (const WorkingSurface& layer : s.layers)
    perLayer.push_back({{"index", layer.index},
                        {"isovalue", layer.isovalue},
                        {"step", layer.isovalue - layer.previousIsovalue},
                        {"regions", layer.regions},
                        {"triangles", layer.mesh.triangles.size()},
                        {"area_mm2", layer.area},
                        {"gap_filler", layer.gapFiller}});
  surfaces["per_layer"] = perLayer;
  surfaces["seconds"] = {{"spacing", s.secondsSpacing},   {"contour", s.secondsContour},
                         {"trim", s.secondsTrim},         {"mend", s.secondsMend},
                         {"fillers", s.secondsFillers},   {"thickness", s.secondsThickness},
                         {"fairness", s.secondsFairness}, {"total", s.secondsTotal}};
  r["surfaces"] = surfaces;

  const Toolpaths& tp = plan.toolpaths;
  nlohmann::ordered_json toolpaths;
  toolpaths["paths"] = tp.paths.size();
  toolpaths["samples"] = tp.samples;
  toolpaths["length_mm"] = tp.length;
  toolpaths["extrusion_mm"] = tp.extrusion;
  toolpaths["extrusion_unit"] = "mm of nominal bead (path width x layer height)";
  toolpaths["layer_height_mm"] = tp.layerHeight;
  toolpaths["thickness_mm"] = {{"p05", tp.thickness.p05},
                               {"p50", tp.thickness.p50},
                               {"p95", tp.thickness.p95},
                               {"max", tp.thickness.max}};
  toolpaths["mean_flow_ratio"] = tp.thickness.flowRatio;
  toolpaths["jumps"] = tp.jumps;
  toolpaths["jump_length_mm"] = tp.jumpLength;
  toolpaths["coverage"] = tp.coverage;
  toolpaths["coverage_samples"] = tp.coverageSamples;
  toolpaths["max_orientation_step_deg"] = tp.maxOrientationStepDeg;
  toolpaths["filtered_samples"] = tp.filtered;
  toolpaths["crest_samples"] = tp.subdivided;
  toolpaths["gouging_corrected"] = tp.gougingCorrected;
  toolpaths["gouging_violations"] = tp.gougingViolations;
  toolpaths["gouging_at_mm"] = pointList(tp.gougingAt);
  toolpaths["cell_corrected"] = tp.cellCorrected;
  toolpaths["beads_corrected"] = tp.beadsCorrected;
  toolpaths["bead_contacts"] = tp.beadContacts;
  toolpaths["middles_added"] = tp.middlesAdded;
  toolpaths["cell_contacts"] = tp.cellContacts;
  toolpaths["beyond_tilt"] = tp.beyondTilt;
  toolpaths["max_tilt_deg"] = plan.options.toolpaths.maxTiltDeg;
  toolpaths["cell_contacts_at_mm"] = pointList(tp.cellContactsAt);
  toolpaths["bead_contacts_at_mm"] = pointList(tp.beadContactsAt);
  toolpaths["regions_without_path"] = tp.regionsWithoutPath;
  toolpaths["area_without_path_mm2"] = tp.areaWithoutPath;
  toolpaths["slivers_left_out"] = tp.sliversLeftOut;
  toolpaths["gap_fill_paths"] = tp.gapFillPaths;
  toolpaths["gap_fill_length_mm"] = tp.gapFillLength;
  toolpaths["gap_fill_left_out"] = tp.gapFillLeftOut;
  toolpaths["bare_spot_paths"] = tp.bareSpotPaths;
  toolpaths["holes_bridged"] = tp.holesBridged;
  toolpaths["support_paths"] = tp.supportPaths;
  toolpaths["support_length_mm"] = tp.supportLength;
  toolpaths["support_area_mm2"] = tp.supportArea;
  toolpaths["support_coverage"] = tp.supportCoverage;
  toolpaths["path_width_mm"] = tp.pathWidth;
  if (plan.options.toolpaths.geodesic == GeodesicMethod::Heat)
    toolpaths["heat_error_mm"] = {{"max", tp.heatError.max},
                                  {"mean", tp.heatError.mean},
                                  {"regions", tp.heatError.regions},
                                  {"vertices", tp.heatError.vertices},
                                  {"fallbacks", tp.heatError.fallbacks}};
  toolpaths["seconds"] = {{"geodesic", tp.secondsGeodesic},    {"spiral", tp.secondsSpiral},
                          {"orient", tp.secondsOrient},        {"thickness", tp.secondsThickness},
                          {"bead_check", tp.secondsBeadCheck}, {"total", tp.secondsTotal}};
  r["toolpaths"] = toolpaths;

  const RobotPlan& rp = plan.robot;
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::ordered_json{v.x(), v.y(), v.z()}; };
  auto pose = [&](const Eigen::Isometry3d& t) {
    nlohmann::ordered_json m = nlohmann::ordered_json::array();
    for (int i = 0; i < 4; ++i)
      m.push_back({t.matrix()(i, 0), t.matrix()(i, 1), t.matrix()(i, 2), t.matrix()(i, 3)});
    return m;
  };
  nlohmann::ordered_json robot;
  robot["samples"] = rp.samples;
  robot["unreachable"] = rp.unreachable;
  robot["unreachable_at_mm"] = pointList(rp.unreachableAt);
  robot["head_in_cell"] = rp.headInCell;
  robot["unprinted_length_mm"] = rp.unprintedLength;
  robot["max_joint_step_deg"] = rp.maxJointStepDeg;
  robot["joint_step_limit_deg"] = plan.options.robot.maxJointStepDeg;
  robot["max_travel_joint_step_deg"] = rp.maxTravelJointStepDeg;
  robot["windups"] = rp.windups;
  robot["discontinuities"] = rp.discontinuities;
  robot["joint_travel_rad"] = rp.jointTravel;
  robot["fabrication_minutes"] = rp.fabricationMinutes;
  robot["print_length_mm"] = rp.printLength;
  robot["travel_length_mm"] = rp.travelLength;
  robot["printing_pieces"] = rp.printingPieces;
  robot["printing_moves_in_contact"] = rp.printingMovesInContact;
  robot["printing_moves_off_path"] = rp.printingMovesOffPath;
  robot["unprinted_segments"] = rp.unprintedSegments;
  robot["unprinted_segment_length_mm"] = rp.unprintedSegmentLength;
  robot["unprinted_segments_at_mm"] = pointList(rp.unprintedSegmentsAt);
  robot["travels"] = rp.travels;
  robot["travels_lifted"] = rp.travelsLifted;
  robot["travels_searched"] = rp.travelsSearched;
  robot["travels_lowered"] = rp.travelsLowered;
  robot["travels_blocked"] = rp.travelsBlocked;
  robot["starts_chosen_again"] = rp.startsChosenAgain;
  robot["ends_chosen_again"] = rp.endsChosenAgain;
  robot["travel_blocked_at_mm"] = pointList(rp.travelBlockedAt);
  robot["travel_clearance_mm"] = plan.options.robot.travelClearance;
  robot["rotations"] = rp.rotations;
  robot["candidates"] = rp.candidates;
  const RobotOptions& ro = plan.options.robot;
  robot["print_feed_mm_s"] = ro.printFeed;
  robot["travel_feed_mm_s"] = ro.travelFeed;
  const Ur5Parameters& arm = rp.cell.arm;
  nlohmann::ordered_json plate = nlohmann::ordered_json::array();
  for (const Eigen::Vector2d& q : plan.plate().outline)
    plate.push_back({q.x(), q.y()});
  auto joints = [](const JointVector& q) {
    return nlohmann::ordered_json{q[0], q[1], q[2], q[3], q[4], q[5]};
  };
  robot["cell"] = {{"arm", "UR5"},
                   {"dh_mm",
                    {{"d1", arm.d1},
                     {"a2", arm.a2},
                     {"a3", arm.a3},
                     {"d4", arm.d4},
                     {"d5", arm.d5},
                     {"d6", arm.d6}}},
                   {"joint_lower_rad", joints(arm.lower)},
                   {"joint_upper_rad", joints(arm.upper)},
                   {"shoulder_offset_mm", arm.shoulderOffset},
                   {"forearm_offset_mm", arm.forearmOffset},
                   {"capsule_radii_mm", arm.capsuleRadii},
                   {"base", pose(rp.cell.base)},
                   {"nozzle_tip_mm", vec(rp.cell.nozzleTip)},
                   {"nozzle_axis", vec(rp.cell.nozzleAxis)},
                   {"platform_offset_mm", rp.cell.adapter.offset},
                   {"adapter_radius_mm", rp.cell.adapter.radius},
                   {"plate_outline_mm", plate},
                   {"plate_thickness_mm", plan.plate().thickness},
                   {"flange_to_part", pose(rp.flangeToPart)},
                   {"table_z_mm", rp.cell.tableZ},
                   {"clearance_mm", rp.cell.clearance}};
  // The extruder as robot.script drives it: on while the output is, at the rate that lays a
  // full-width bead at the print feed.
  // With speed control the rate is one; with analog control the analog output scales it.
  nlohmann::ordered_json extruder = {{"flow_control", toString(ro.flowControl)},
                                     {"signal", "digital"},
                                     {"output", ro.extrusionOutput},
                                     {"rate_mm_s", ro.printFeed}};
  if (ro.flowControl == FlowControl::Analog) {
    extruder["analog_output"] = ro.extruderAnalogOutput;
    extruder["full_scale_rate_mm_s"] = analogFullScale(ro);
  }
  {
    const PrintingSpeeds speeds = printingSpeeds(rp, ro);
    extruder["max_tool_speed_mm_s"] = speeds.maxToolSpeed;
    extruder["tool_speed_limit_mm_s"] = ro.maxToolSpeed;
    // What the printing moves ask of the joints, against the arm's limit.
    extruder["max_joint_speed_rad_s"] = speeds.maxJointSpeed;
    extruder["joint_speed_limit_rad_s"] = ro.maxJointSpeed;
    extruder["moves_beyond_joint_speed"] = speeds.beyondJointSpeed;
  }
  extruder["unit"] = "mm of nominal bead (path width x layer height) a second";
  robot["extruder"] = extruder;
  robot["seconds"] = rp.seconds;
  robot["seconds_poses"] = rp.secondsPoses;
  robot["seconds_pieces"] = rp.secondsPieces;
  robot["seconds_travel"] = rp.secondsTravel;
  r["robot"] = robot;

  // The decomposition's two stages (peel, then grow with supports) are reported as one.
  nlohmann::ordered_json stages = nlohmann::ordered_json::object();
  for (const StageRecord& s : plan.stages) {
    const bool part = s.name == stageName(Stage::Peel) || s.name == stageName(Stage::Grow);
    const std::string name = part ? "decompose" : s.name;
    if (stages.contains(name)) {
      stages[name]["seconds"] = stages[name]["seconds"].get<double>() + s.seconds;
      stages[name]["peak_rss_mb"] =
          std::max(stages[name]["peak_rss_mb"].get<double>(), s.peakMemoryMb);
    } else {
      stages[name] = {{"seconds", s.seconds}, {"peak_rss_mb", s.peakMemoryMb}};
    }
  }
  r["stages"] = stages;
  r["peak_rss_mb"] = plan.peakMemoryMb;
  r["seconds_total"] = plan.secondsTotal;
  return r;
}

nlohmann::ordered_json gcodeReport(const GcodeStats& stats, const GcodeOptions& options) {
  const TableKinematics& k = options.kinematics;
  return {{"axes", k.axes == TableAxes::AC ? "AC" : "BC"},
          {"extrusion_letter", std::string(1, options.extrusionLetter)},
          {"extrusion_unit", "mm of nominal bead (path width x layer height)"},
          {"pivot_mm", {k.pivot.x(), k.pivot.y(), k.pivot.z()}},
          {"part_offset_mm", {k.partOffset.x(), k.partOffset.y(), k.partOffset.z()}},
          {"tilt_limits_deg", {k.minTiltDeg, k.maxTiltDeg}},
          {"samples", stats.samples},
          {"beyond_limits", stats.beyondLimits},
          {"left_out", stats.leftOut},
          {"left_out_extrusion_mm", stats.leftOutExtrusion},
          {"left_out_at_mm", pointList(stats.leftOutAt)},
          {"moves_left_out_for_the_cell", stats.headBreaks},
          {"moves_left_out_for_the_cell_at_mm", pointList(stats.headBreaksAt)},
          {"moves_left_out_for_the_part", stats.partBreaks},
          {"moves_left_out_for_the_part_at_mm", pointList(stats.partBreaksAt)},
          {"held_near_vertical", stats.held},
          {"max_held_error_deg", stats.maxHeldErrorDeg},
          {"max_tip_deviation_mm", options.maxTipDeviation},
          {"moves_split", stats.movesSplit},
          {"pieces_added", stats.piecesAdded},
          {"max_tilt_step_deg", stats.maxTiltStepDeg},
          {"max_c_step_deg", stats.maxCStepDeg},
          {"extrusion", stats.extrusion}};
}

} // namespace accrete::core
