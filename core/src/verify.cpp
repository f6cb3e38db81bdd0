#include "accrete/core/verify.h"

#include "accrete/core/errors.h"
#include "accrete/core/report.h"
#include "accrete/core/resources.h"
#include "verify_checks.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <numeric>

namespace accrete::core {

namespace verify {

namespace {

// Distance from p to the plate's top face.
double plateDistance(const ConvexPrism& plate, const Eigen::Vector3d& p) {
  const std::vector<Eigen::Vector2d>& o = plate.outline;
  const Eigen::Vector2d q = p.head<2>();
  bool inside = o.size() >= 3;
  double edge = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < o.size(); ++i) {
    const Eigen::Vector2d& a = o[i];
    const Eigen::Vector2d& b = o[(i + 1) % o.size()];
    const Eigen::Vector2d ab = b - a;
    inside &= ab.x() * (q.y() - a.y()) - ab.y() * (q.x() - a.x()) >= 0.0;
    const double t = std::clamp((q - a).dot(ab) / std::max(1e-300, ab.squaredNorm()), 0.0, 1.0);
    edge = std::min(edge, (a + t * ab - q).norm());
  }
  const double dz = p.z() - plate.zMax;
  return inside ? std::abs(dz) : std::hypot(edge, dz);
}

} // namespace

Material buildMaterial(const VerifyInput& in) {
  std::vector<MaterialRow> rows(in.samples.size());
  for (size_t s = 0; s < rows.size(); ++s) {
    const ToolpathRow& r = in.samples[s];
    rows[s] = {r.point, r.direction, r.extrusion, r.thickness, r.layer, r.pathStart};
  }
  return buildMaterial(rows, in.pathWidth, in.layerHeight);
}

double restingDistance(const Material& m, const ConvexPrism& plate, const Eigen::Vector3d& p,
                       int32_t before) {
  double best = plateDistance(plate, p);
  m.index.search<true>(
      0, before, [&](const NodeBox& box) { return box.box().exteriorDistance(p); },
      [&] { return best; }, [&](const Bead& b) { best = std::min(best, b.topDistance(p)); });
  return best;
}

CellModel cellModel(const VerifyInput& in) {
  CellModel cell;
  cell.platform = in.platform;
  cell.plate = in.plate;
  if (in.hasRobot) {
    // The adapter from the flange's face to the plate's bottom, on the flange's axis.
    const Eigen::Isometry3d flange = in.flangeToPart.inverse(); // the flange in the part frame
    const Eigen::Vector3d face = flange.translation(), up = flange.linear().col(2);
    const double length = std::max(0.0, in.cell.adapter.offset + in.plate.zMin);
    cell.adapter = ConvexCylinder{face, up, length, in.cell.adapter.radius};
  }
  return cell;
}

std::array<double, 4> percentiles(std::vector<double>& values) {
  if (values.empty())
    return {0.0, 0.0, 0.0, 0.0};
  std::sort(values.begin(), values.end());
  auto at = [&](double q) {
    return values[std::min(values.size() - 1, size_t(q * double(values.size() - 1) + 0.5))];
  };
  return {at(0.50), at(0.95), at(0.99), values.back()};
}

namespace {

VerifyLocation rowLocation(const VerifyInput& in, size_t row, double value, std::string what) {
  return {int64_t(row), in.samples[row].layer, in.samples[row].point, value, std::move(what)};
}

// 1. Every bead rests on what was printed before it, or on the plate.
void checkResting(const VerifyInput& in, const VerifyOptions& o, const Material& m,
                  std::vector<double>& rest, VerifyCheck& check) {
  const size_t n = in.samples.size();
  rest.assign(n, 0.0);
  tbb::parallel_for(size_t(0), n, [&](size_t s) {
    rest[s] = restingDistance(m, in.plate, in.samples[s].point, m.layerBegin[s]);
  });
  const double limit = o.restingLimit * in.layerHeight;
  const double figure = o.restingFigure * in.layerHeight;
  std::vector<double> values;
  int64_t beyondFigure = 0;
  for (size_t s = 0; s < n; ++s) {
    if (!extruding(m, s))
      continue;
    values.push_back(rest[s]);
    beyondFigure += rest[s] > figure;
    if (rest[s] > limit) {
      ++check.count;
      locate(check, o.maxLocations, rowLocation(in, s, rest[s], "farther from earlier material"));
    }
  }
  char counted[80];
  std::snprintf(counted, sizeof counted, "beads > %.3g mm off earlier material", limit);
  conclude(check, counted, int64_t(values.size()), "mm");
  const std::array<double, 4> p = percentiles(values);
  check.worst = p[3];
  check.figures = {{"layer_height_mm", in.layerHeight},
                   {"limit_mm", limit},
                   {"p50_mm", p[0]},
                   {"p95_mm", p[1]},
                   {"p99_mm", p[2]},
                   {"max_mm", p[3]},
                   {"beyond_limit", check.count},
                   {"beyond_1_25_layer_heights", beyondFigure},
                   {"beyond_1_25_fraction",
                    values.empty() ? 0.0 : double(beyondFigure) / double(values.size())}};
  char line[200];
  std::snprintf(line, sizeof line,
                "%lld of %lld beads farther than %.2f mm from earlier material (p50 %.2f, p95 "
                "%.2f, max %.2f mm)",
                static_cast<long long>(check.count), static_cast<long long>(check.total), limit,
                p[0], p[1], p[3]);
  check.summary = line;
}

// 2. The extruded cross-section against the space to fill: the bead's local thickness (the
// resting distance of its segment's ends, averaged) times its width (up to half a path
// width on either side, less where a neighbouring bead of the layer is nearer).
void checkFlow(const VerifyInput& in, const VerifyOptions& o, const Material& m,
               const std::vector<double>& rest, const std::optional<MachineRun>& robot,
               const std::optional<MachineRun>& gcode, VerifyCheck& check) {
  const size_t n = in.samples.size();
  const double w = in.pathWidth, h = in.layerHeight;
  std::vector<double> space(n, 0.0), length(n, 0.0);
  // The layers' boundaries, where a bead has no room to spread.
  std::map<int32_t, int32_t> firstRow;
  for (size_t s = 0; s < n; ++s)
    firstRow.try_emplace(in.samples[s].layer, int32_t(s));
  const BeadIndex walls = wallIndex(
      in.surfaceBoundary,
      [&](int32_t layer) {
        const auto it = firstRow.find(layer);
        return it == firstRow.end() ? -1 : it->second;
      },
      std::max(1.0, 2.0 * w));
  tbb::parallel_for(size_t(0), n, [&](size_t s) {
    if (!extruding(m, s))
      return;
    const Bead& own = m.index.beads()[size_t(m.bead[s])];
    const Eigen::Vector3d t = (in.samples[s - 1].direction + in.samples[s].direction).normalized();
    length[s] = (own.top1 - own.top0).norm();
    // The space's thickness: the resting distances of the segment's ends, averaged.
    const double thickness = std::max(0.02 * h, 0.5 * (rest[s - 1] + rest[s]));
    space[s] =
        std::max(0.05 * w, freeWidth(m.index, own, t, m.layerBegin[s], m.layerEnd[s], w, &walls)) *
        thickness;
  });
  struct Source {
    const char* name;
    std::function<double(size_t)> extrusion; // mm of full-width bead into the row
    const MachineRun* run;
  };
  std::vector<Source> sources = {
      {"toolpaths.csv", [&](size_t s) { return in.samples[s].extrusion; }, nullptr}};
  if (gcode)
    sources.push_back({"print.gcode", [&](size_t s) { return gcode->extrusion[s]; }, &*gcode});
  if (robot)
    sources.push_back({"robot.script", [&](size_t s) { return robot->extrusion[s]; }, &*robot});
  check.ran = true;
  check.counted = "segments off by > 20 %";
  check.unit = "ratio";
  check.worst = 1.0;
  check.passed = true;
  std::string summary;
  double worstSpread = 0.0;
  double totalLength = 0.0, failingLength = 0.0;
  nlohmann::ordered_json perSource = nlohmann::ordered_json::object();
  for (const Source& source : sources) {
    double total = 0.0, within = 0.0, over = 0.0, under = 0.0;
    std::vector<double> ratios;
    for (size_t s = 0; s < n; ++s) {
      // A bead the machine does not print is the completeness check's.
      if (!extruding(m, s) || !(length[s] > 0.0) || (source.run && !source.run->printed[s]))
        continue;
      const double deposited = source.extrusion(s) / length[s] * w * h;
      const double ratio = deposited / space[s];
      total += length[s];
      ratios.push_back(ratio);
      if (ratio >= o.flowLow && ratio <= o.flowHigh) {
        within += length[s];
      } else {
        ++check.count;
        locate(check, o.maxLocations,
               rowLocation(in, s, ratio,
                           std::string(ratio > 1.0 ? "over-extruded" : "under-extruded") + " (" +
                               source.name + ")"));
      }
      over += ratio > o.flowOver ? length[s] : 0.0;
      under += ratio < o.flowUnder ? length[s] : 0.0;
      // The worst is the ratio farthest from 1 either way (nothing extruded: 0).
      const double spread =
          ratio > 0.0 ? std::abs(std::log(ratio)) : std::numeric_limits<double>::infinity();
      if (spread > worstSpread) {
        worstSpread = spread;
        check.worst = ratio;
      }
    }
    const double share = total > 0.0 ? within / total : 1.0;
    const bool ok = share >= o.flowShare && (!source.run || source.run->strayExtrusion < 1e-6);
    check.passed &= ok;
    totalLength += total;
    failingLength += total - within;
    const std::array<double, 4> p = percentiles(ratios);
    perSource[source.name] = {{"extruding_mm", total},
                              {"within_share", share},
                              {"over_share", total > 0.0 ? over / total : 0.0},
                              {"under_share", total > 0.0 ? under / total : 0.0},
                              {"ratio_p50", p[0]},
                              {"stray_extrusion_mm", source.run ? source.run->strayExtrusion : 0.0},
                              {"stray_moves", source.run ? source.run->strayMoves : 0}};
    char part[160];
    std::snprintf(part, sizeof part,
                  "%s%s %.1f %% within %.2f-%.2f (%.1f %% over %.2f, %.1f %% under %.2f)",
                  summary.empty() ? "" : "; ", source.name, 100.0 * share, o.flowLow, o.flowHigh,
                  100.0 * (total > 0.0 ? over / total : 0.0), o.flowOver,
                  100.0 * (total > 0.0 ? under / total : 0.0), o.flowUnder);
    summary += part;
    if (source.run && source.run->strayExtrusion > 1e-6) {
      std::snprintf(part, sizeof part, ", %.1f mm extruded off the paths",
                    source.run->strayExtrusion);
      summary += part;
    }
  }
  check.total =
      int64_t(std::count_if(length.begin(), length.end(), [](double l) { return l > 0.0; }));
  check.fraction = totalLength > 0.0 ? failingLength / totalLength : 0.0;
  check.figures = {{"path_width_mm", w},
                   {"layer_height_mm", h},
                   {"allowed", {o.flowLow, o.flowHigh}},
                   {"required_share", o.flowShare},
                   {"sources", perSource}};
  check.summary = summary;
}

// 3. The head against every bead laid before it, the layer's own included.
void checkHeadPrinted(const VerifyInput& in, const VerifyOptions& o, const Material& m,
                      VerifyCheck& check) {
  const size_t n = in.samples.size();
  std::vector<double> depth(n, 0.0);
  tbb::parallel_for(size_t(0), n, [&](size_t s) {
    const ToolpathRow& r = in.samples[s];
    if (const auto d =
            headIntoBeads(m, in.head, r.point, r.direction, int32_t(s), o.contactTolerance))
      depth[s] = -*d;
  });
  for (size_t s = 0; s < n; ++s)
    if (depth[s] > 0.0) {
      ++check.count;
      check.worst = std::max(check.worst, depth[s]);
      locate(check, o.maxLocations, rowLocation(in, s, depth[s], "head into earlier beads"));
    }
  conclude(check, "samples with the head in beads", int64_t(n), "mm");
  check.figures = {{"head",
                    {{"cone_half_angle_deg", in.head.coneHalfAngleDeg()},
                     {"cone_length_mm", in.head.coneLength},
                     {"block_radius_mm", in.head.blockRadius},
                     {"block_height_mm", in.head.blockHeight},
                     {"carriage_length_mm", in.head.carriageLength},
                     {"tip_zone_mm", in.head.tipZone}}},
                   {"contact_tolerance_mm", o.contactTolerance}};
  char line[160];
  std::snprintf(
      line, sizeof line, "%lld of %lld samples put the head into earlier beads (deepest %.2f mm)",
      static_cast<long long>(check.count), static_cast<long long>(check.total), check.worst);
  check.summary = line;
}

// 4. The head against the plate the part is printed on and the adapter that carries it.
void checkHeadCell(const VerifyInput& in, const VerifyOptions& o, const CellModel& cell,
                   VerifyCheck& check) {
  const size_t n = in.samples.size();
  std::vector<const char*> what(n, nullptr);
  tbb::parallel_for(size_t(0), n, [&](size_t s) {
    what[s] = cell.headInto(in.head, in.samples[s].point, in.samples[s].direction);
  });
  int64_t plate = 0, adapter = 0;
  for (size_t s = 0; s < n; ++s)
    if (what[s]) {
      ++check.count;
      (what[s][0] == 'p' ? plate : adapter) += 1;
      // How far the printing direction turns from the plate's normal.
      const double tilt =
          std::acos(std::clamp(in.samples[s].direction.z(), -1.0, 1.0)) * 180.0 / kPi;
      check.worst = std::max(check.worst, tilt);
      locate(check, o.maxLocations,
             rowLocation(in, s, tilt, std::string("head into the ") + what[s]));
    }
  conclude(check, "samples with the head in the cell", int64_t(n), "deg from the plate's normal");
  check.figures = {{"plate_contacts", plate}, {"adapter_contacts", adapter}};
  char line[160];
  std::snprintf(line, sizeof line,
                "%lld of %lld samples put the head into the plate (%lld) or its adapter (%lld)",
                static_cast<long long>(check.count), static_cast<long long>(check.total),
                static_cast<long long>(plate), static_cast<long long>(adapter));
  check.summary = line;
}

// 9. Every working surface is one a nozzle can ride: no fold (neighbouring triangles turning by
// over 120 degrees), no region crossing itself, no triangle of no area.
void checkSurfaces(const VerifyInput& in, const VerifyOptions& o, VerifyCheck& check) {
  if (!in.surfaceFairness)
    return;
  const SurfaceFairness& f = *in.surfaceFairness;
  check.count = f.folded + f.selfIntersecting + f.degenerate;
  check.worst = f.p99Deg;
  for (const auto& [layer, at] : f.selfIntersectingAt)
    locate(check, o.maxLocations, {-1, layer, at, 0.0, "region crossing itself"});
  for (const auto& [layer, at] : f.foldedAt)
    locate(check, o.maxLocations, {-1, layer, at, 0.0, "folded edge"});
  for (const auto& [layer, at] : f.degenerateAt)
    locate(check, o.maxLocations, {-1, layer, at, 0.0, "degenerate triangle"});
  conclude(check, "folds, self-intersecting regions and degenerate triangles",
           f.interiorEdges + f.regions, "deg (normal change p99)");
  check.figures = {{"interior_edges", f.interiorEdges},
                   {"normal_change_p99_deg", f.p99Deg},
                   {"folded_edges", f.folded},
                   {"regions", f.regions},
                   {"self_intersecting_regions", f.selfIntersecting},
                   {"degenerate_triangles", f.degenerate}};
  char line[200];
  std::snprintf(line, sizeof line,
                "%lld folded edges of %lld, %lld of %lld regions crossing themselves, %lld "
                "degenerate triangles; normal change p99 %.1f deg",
                static_cast<long long>(f.folded), static_cast<long long>(f.interiorEdges),
                static_cast<long long>(f.selfIntersecting), static_cast<long long>(f.regions),
                static_cast<long long>(f.degenerate), f.p99Deg);
  check.summary = line;
}

VerifyCheck named(const char* name) {
  VerifyCheck c;
  c.name = name;
  return c;
}

} // namespace

} // namespace verify

bool Verification::passed() const {
  return std::all_of(checks.begin(), checks.end(), [](const VerifyCheck& c) { return c.passed; });
}

const VerifyCheck* Verification::check(const std::string& name) const {
  for (const VerifyCheck& c : checks)
    if (c.name == name)
      return &c;
  return nullptr;
}

Verification computeVerification(const VerifyInput& in, const VerifyOptions& o,
                                 Progress* progress) {
  using namespace verify;
  if (progress)
    progress->beginStage("verify");
  Stopwatch clock;
  Verification out;
  VerifyCheck resting = named("resting"), flow = named("flow"), headPrinted = named("head_printed"),
              headCell = named("head_cell"), moves = named("moves"),
              completeness = named("completeness"), voxelOrder = named("voxel_order"),
              surfaces = named("surfaces"), consistency = named("consistency");
  Stopwatch step;
  // Each check's seconds, from the end of the one before.
  auto timed = [&](VerifyCheck& c) {
    c.seconds = step.seconds();
    step = Stopwatch();
  };
  const Material material = buildMaterial(in);
  const CellModel cell = cellModel(in);
  const double secondsMaterial = step.seconds();
  step = Stopwatch();
  reportProgress(progress, 0.05);
  std::vector<double> rest;
  checkResting(in, o, material, rest, resting);
  timed(resting);
  reportProgress(progress, 0.15);
  checkHeadPrinted(in, o, material, headPrinted);
  timed(headPrinted);
  reportProgress(progress, 0.3);
  checkHeadCell(in, o, cell, headCell);
  timed(headCell);
  std::optional<MachineRun> robot, gcode;
  checkMoves(in, o, material, cell, moves, robot, gcode, progress);
  timed(moves);
  reportProgress(progress, 0.75);
  checkFlow(in, o, material, rest, robot, gcode, flow);
  timed(flow);
  reportProgress(progress, 0.85);
  checkCompleteness(in, o, material, robot, gcode, completeness);
  timed(completeness);
  checkConsistency(in, o, robot, gcode, consistency);
  timed(consistency);
  checkVoxelOrder(in, o, voxelOrder, progress);
  timed(voxelOrder);
  checkSurfaces(in, o, surfaces);
  timed(surfaces);
  out.secondsMaterial = secondsMaterial;
  out.checks = {std::move(resting),    std::move(flow),     std::move(headPrinted),
                std::move(headCell),   std::move(moves),    std::move(completeness),
                std::move(voxelOrder), std::move(surfaces), std::move(consistency)};
  out.seconds = clock.seconds();
  reportProgress(progress, 1.0);
  if (progress)
    progress->endStage();
  return out;
}

nlohmann::ordered_json verificationToJson(const Verification& v) {
  nlohmann::ordered_json j;
  j["passed"] = v.passed();
  nlohmann::ordered_json failed = nlohmann::ordered_json::array();
  for (const VerifyCheck& c : v.checks)
    if (!c.passed)
      failed.push_back(c.name);
  j["failed"] = failed;
  nlohmann::ordered_json checks = nlohmann::ordered_json::object();
  for (const VerifyCheck& c : v.checks) {
    nlohmann::ordered_json k;
    k["passed"] = c.passed;
    k["ran"] = c.ran;
    k["count"] = c.count;
    k["total"] = c.total;
    k["fraction"] = c.fraction;
    k["worst"] = c.worst;
    k["unit"] = c.unit;
    k["summary"] = c.summary;
    k["seconds"] = c.seconds;
    for (const auto& [key, value] : c.figures.items())
      k[key] = value;
    nlohmann::ordered_json at = nlohmann::ordered_json::array();
    for (const VerifyLocation& l : c.locations) {
      nlohmann::ordered_json e;
      if (l.sample >= 0)
        e["sample"] = l.sample;
      e["layer"] = l.layer;
      e["at_mm"] = {l.at.x(), l.at.y(), l.at.z()};
      e["value"] = l.value;
      e["what"] = l.what;
      at.push_back(e);
    }
    k["locations"] = at;
    checks[c.name] = k;
  }
  j["checks"] = checks;
  j["seconds"] = v.seconds;
  return j;
}

Verification verificationFromJson(const nlohmann::json& section, const std::string& name) {
  static const char* const kOrder[] = {"resting",     "flow",     "head_printed",
                                       "head_cell",   "moves",    "completeness",
                                       "voxel_order", "surfaces", "consistency"};
  static const char* const kFields[] = {"passed", "ran",  "count",   "total",     "fraction",
                                        "worst",  "unit", "summary", "locations", "seconds"};
  Verification v;
  try {
    const nlohmann::json& checks = section.at("checks");
    for (const char* checkName : kOrder) {
      if (!checks.contains(checkName))
        continue;
      const nlohmann::json& j = checks.at(checkName);
      VerifyCheck c;
      c.name = checkName;
      c.passed = j.at("passed").get<bool>();
      c.ran = j.at("ran").get<bool>();
      c.count = j.at("count").get<int64_t>();
      c.total = j.at("total").get<int64_t>();
      c.fraction = j.at("fraction").get<double>();
      c.worst = j.at("worst").get<double>();
      c.unit = j.at("unit").get<std::string>();
      c.summary = j.at("summary").get<std::string>();
      c.seconds = j.value("seconds", 0.0);
      for (const nlohmann::json& l : j.at("locations")) {
        VerifyLocation at;
        at.sample = l.value("sample", int64_t(-1));
        at.layer = l.at("layer").get<int32_t>();
        const nlohmann::json& p = l.at("at_mm");
        at.at = {p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>()};
        at.value = l.at("value").get<double>();
        at.what = l.at("what").get<std::string>();
        c.locations.push_back(std::move(at));
      }
      for (const auto& [key, value] : j.items())
        if (std::find(std::begin(kFields), std::end(kFields), key) == std::end(kFields))
          c.figures[key] = value;
      v.checks.push_back(std::move(c));
    }
    v.seconds = section.value("seconds", 0.0);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("malformed verify section: ") + e.what(), name);
  }
  return v;
}

std::vector<VerifyLocation> failureLocations(const Verification& v) {
  std::vector<VerifyLocation> out;
  for (const VerifyCheck& c : v.checks)
    if (c.ran && !c.passed)
      out.insert(out.end(), c.locations.begin(), c.locations.end());
  return out;
}

void addVerificationToReport(const std::filesystem::path& folder, const Verification& v,
                             double peakMemoryMb) {
  const std::filesystem::path path = folder / "report.json";
  nlohmann::ordered_json report;
  {
    std::ifstream in(path);
    if (!in)
      throw Error("cannot open", path.string());
    try {
      report = nlohmann::ordered_json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw Error(std::string("malformed report: ") + e.what(), path.string());
    }
  }
  report["verify"] = verificationToJson(v);
  report["stages"]["verify"] = {{"seconds", v.seconds}, {"peak_rss_mb", peakMemoryMb}};
  report["peak_rss_mb"] = std::max(report.value("peak_rss_mb", 0.0), peakMemoryMb);
  report["seconds_total"] = report.value("seconds_total", 0.0) + v.seconds;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << formatJson(report);
  out.flush();
  if (!out)
    throw Error("cannot write", path.string());
}

std::string verificationSummary(const Verification& v) {
  int failed = 0;
  std::string what;
  for (const VerifyCheck& c : v.checks)
    if (!c.passed) {
      ++failed;
      char part[200];
      std::snprintf(part, sizeof part, "%s%s %lld %s (%.2g %%)", what.empty() ? "" : ", ",
                    c.name.c_str(), static_cast<long long>(c.count), c.counted.c_str(),
                    100.0 * c.fraction);
      what += part;
    }
  if (!failed)
    return "all " + std::to_string(v.checks.size()) + " checks hold";
  return std::to_string(failed) + " of " + std::to_string(v.checks.size()) +
         " checks fail: " + what + " (accrete verify DIR tells more)";
}

std::string formatWorst(const VerifyCheck& c) {
  char text[64];
  if (c.unit == "mm")
    std::snprintf(text, sizeof text, "%.2f mm", c.worst);
  else if (c.unit.rfind("deg", 0) == 0)
    std::snprintf(text, sizeof text, "%.1f deg", c.worst);
  else if (c.unit == "ratio")
    std::snprintf(text, sizeof text, "x%.2f", c.worst);
  else
    return "-";
  return text;
}

std::string verificationTable(const Verification& v) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-13s %-6s %10s %9s %12s  %s\n", "check", "result", "count",
                "fraction", "worst", "what");
  out += line;
  for (const VerifyCheck& c : v.checks) {
    std::snprintf(line, sizeof line, "%-13s %-6s %10lld %8.2f%% %12s  %s\n", c.name.c_str(),
                  !c.ran     ? "skip"
                  : c.passed ? "ok"
                             : "FAIL",
                  static_cast<long long>(c.count), 100.0 * c.fraction, formatWorst(c).c_str(),
                  c.summary.c_str());
    out += line;
  }
  return out;
}

} // namespace accrete::core
