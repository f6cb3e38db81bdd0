#include "accrete/core/cell_file.h"

#include "accrete/core/errors.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>

namespace accrete::core {

namespace {

// Reads one section's keys, each at most once, and refuses any it does not know.
class Section {
public:
  Section(const nlohmann::json& j, std::string path, const std::string& file)
      : j_(j), path_(std::move(path)), file_(file) {
    if (!j.is_object())
      fail(path_, path_.empty() ? "expected a JSON object" : "expected an object");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw Error(key.empty() ? what : key + ": " + what, file_);
  }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }

  bool has(const char* k) const { return j_.contains(k); }
  const nlohmann::json& at(const char* k) const { return j_.at(k); }

  void only(std::initializer_list<const char*> known) const {
    for (const auto& [k, v] : j_.items()) {
      bool ok = false;
      for (const char* n : known)
        ok |= k == n;
      if (!ok)
        fail(key(k), "unknown key");
    }
  }

  double number(const char* k, bool positive) const {
    const nlohmann::json& v = j_.at(k);
    if (!v.is_number() || !std::isfinite(v.get<double>()) || (positive && !(v.get<double>() > 0.0)))
      fail(key(k), positive ? "expected a positive number" : "expected a number");
    return v.get<double>();
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const char* k, bool positive) const {
    const nlohmann::json& v = j_.at(k);
    Eigen::Matrix<double, N, 1> out;
    bool ok = v.is_array() && v.size() == size_t(N);
    for (int i = 0; ok && i < N; ++i) {
      ok = v[size_t(i)].is_number() && std::isfinite(v[size_t(i)].get<double>()) &&
           (!positive || v[size_t(i)].get<double>() > 0.0);
      if (ok)
        out[i] = v[size_t(i)].get<double>();
    }
    if (!ok)
      fail(key(k), "expected " + std::to_string(N) + (positive ? " positive" : "") + " numbers");
    return out;
  }

  Section section(const char* k) const { return Section(j_.at(k), key(k), file_); }

private:
  const nlohmann::json& j_;
  std::string path_;
  const std::string& file_;
};

} // namespace

void applyCellJson(const std::string& text, const std::string& name, PlanOptions& options) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(std::string("not JSON: ") + e.what(), name);
  }
  PlanOptions o = options; // nothing changes unless all of it reads
  const Section top(j, "", name);
  top.only({"plate", "adapter", "nozzle", "head", "robot"});
  if (top.has("plate")) {
    const Section s = top.section("plate");
    s.only({"size_mm", "margin_mm", "thickness_mm"});
    if (s.has("size_mm")) {
      if (s.at("size_mm") == "auto")
        o.platform.size.reset();
      else
        o.platform.size = s.vector<2>("size_mm", true);
    }
    if (s.has("margin_mm"))
      o.platform.margin = s.number("margin_mm", false);
    if (s.has("margin_mm") && o.platform.margin < 0.0)
      s.fail(s.key("margin_mm"), "expected 0 or more");
    if (s.has("thickness_mm"))
      o.platform.thickness = s.number("thickness_mm", true);
  }
  if (top.has("adapter")) {
    const Section s = top.section("adapter");
    s.only({"offset_mm", "radius_mm"});
    if (s.has("offset_mm"))
      o.robot.cell.adapter.offset = s.number("offset_mm", true);
    if (s.has("radius_mm"))
      o.robot.cell.adapter.radius = s.number("radius_mm", true);
  }
  if (top.has("nozzle")) {
    const Section s = top.section("nozzle");
    s.only({"tip_mm", "axis", "cone_half_angle_deg", "cone_length_mm", "clearance_mm"});
    if (s.has("tip_mm"))
      o.robot.cell.nozzleTip = s.vector<3>("tip_mm", false);
    if (s.has("axis")) {
      const Eigen::Vector3d a = s.vector<3>("axis", false);
      if (!(a.norm() > 0.0))
        s.fail(s.key("axis"), "expected a direction, not zero");
      o.robot.cell.nozzleAxis = a.normalized();
    }
    if (s.has("cone_half_angle_deg")) {
      o.toolpaths.nozzle.coneHalfAngleDeg = s.number("cone_half_angle_deg", true);
      if (o.toolpaths.nozzle.coneHalfAngleDeg >= 90.0)
        s.fail(s.key("cone_half_angle_deg"), "expected below 90 degrees");
    }
    if (s.has("cone_length_mm"))
      o.toolpaths.nozzle.coneLength = s.number("cone_length_mm", true);
    if (s.has("clearance_mm"))
      o.toolpaths.nozzle.clearance = s.number("clearance_mm", false);
  }
  if (top.has("head")) {
    const Section s = top.section("head");
    s.only({"heater_block_mm", "carriage_length_mm"});
    if (s.has("heater_block_mm")) {
      const Eigen::Vector2d b = s.vector<2>("heater_block_mm", true);
      o.toolpaths.nozzle.blockWidth = b.x();
      o.toolpaths.nozzle.blockHeight = b.y();
    }
    if (s.has("carriage_length_mm"))
      o.toolpaths.nozzle.carriageLength = s.number("carriage_length_mm", false);
  }
  if (top.has("robot")) {
    const Section s = top.section("robot");
    s.only({"table_z_mm", "clearance_mm"});
    if (s.has("table_z_mm"))
      o.robot.cell.tableZ = s.number("table_z_mm", false);
    if (s.has("clearance_mm"))
      o.robot.cell.clearance = s.number("clearance_mm", false);
    if (s.has("clearance_mm") && o.robot.cell.clearance < 0.0)
      s.fail(s.key("clearance_mm"), "expected 0 or more");
  }
  options = std::move(o);
}

void applyCellFile(const std::filesystem::path& file, PlanOptions& options) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw Error("cannot read the cell file", file.string());
  std::ostringstream text;
  text << in.rdbuf();
  applyCellJson(text.str(), file.string(), options);
}

} // namespace accrete::core
