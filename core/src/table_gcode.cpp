#include "accrete/core/table_gcode.h"

#include "accrete/core/errors.h"
#include "accrete/core/geometry.h"

#include <Eigen/Geometry>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <istream>
#include <limits>
#include <ostream>
#include <string>
#include <string_view>

namespace accrete::core {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Comparisons between the two candidate poses: closer than this counts as a tie, so that the
// choice does not hinge on rounding.
constexpr double kTieDeg = 1e-9;

double radians(double degrees) {
  return degrees * (kPi / 180.0);
}
double degrees(double radians) {
  return radians * (180.0 / kPi);
}

Eigen::Matrix3d tiltRotation(double tiltDeg, TableAxes axes) {
  const Eigen::Vector3d axis =
      axes == TableAxes::AC ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return Eigen::AngleAxisd(radians(tiltDeg), axis).toRotationMatrix();
}

Eigen::Matrix3d cRotation(double cDeg) {
  return Eigen::AngleAxisd(radians(cDeg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// The tilt that brings u = Rz(C) t nearest machine +Z: it zeroes u's component across the tilt
// axis' plane (y for A, x for B), leaving the component along the axis as the error.
double tiltFor(const Eigen::Vector3d& u, TableAxes axes) {
  return axes == TableAxes::AC ? degrees(std::atan2(u.y(), u.z()))
                               : degrees(std::atan2(-u.x(), u.z()));
}

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return degrees(std::atan2(a.cross(b).norm(), a.dot(b)));
}

bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

// ---- Writing ----

// Builds one line at a time; numbers go through std::to_chars, which ignores locales.
class LineWriter {
public:
  LineWriter(std::ostream& out, int decimals) : out_(out), decimals_(decimals) {}

  LineWriter& text(std::string_view s) {
    line_.append(s);
    return *this;
  }

  LineWriter& word(char letter, double value) {
    if (!line_.empty())
      line_.push_back(' ');
    line_.push_back(letter);
    number(value);
    return *this;
  }

  void number(double value) {
    // Fixed notation of any finite double fits: 309 digits, the point and the decimals.
    std::array<char, 400> buffer{};
    const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value,
                                      std::chars_format::fixed, decimals_);
    std::string_view s(buffer.data(), size_t(result.ptr - buffer.data()));
    // "-0.0000" reads as zero but looks like a sign change; write it as "0.0000".
    if (!s.empty() && s.front() == '-' && s.find_first_not_of("0.", 1) == std::string_view::npos)
      s.remove_prefix(1);
    line_.append(s);
  }

  void integer(int64_t value) {
    std::array<char, 24> buffer{};
    const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
    line_.append(buffer.data(), size_t(result.ptr - buffer.data()));
  }

  void end() {
    line_.push_back('\n');
    out_.write(line_.data(), std::streamsize(line_.size()));
    line_.clear();
  }

  void comment(std::string_view s) { text(s.empty() ? ";" : "; ").text(s).end(); }

private:
  std::ostream& out_;
  int decimals_;
  std::string line_;
};

void checkOptions(const GcodeOptions& options) {
  const char tilt = tiltLetter(options.kinematics.axes);
  const char e = char(std::toupper(static_cast<unsigned char>(options.extrusionLetter)));
  if (!std::isalpha(static_cast<unsigned char>(e)) ||
      std::string_view("XYZCFGMNOT").find(e) != std::string_view::npos || e == tilt)
    throw Error(std::string("extrusion letter '") + options.extrusionLetter +
                "' is not a free axis letter");
  if (options.decimals < 0 || options.decimals > 12)
    throw Error("G-code decimals must be within 0..12");
  if (!(options.printFeed > 0.0) || !(options.travelFeed > 0.0) ||
      !std::isfinite(options.printFeed) || !std::isfinite(options.travelFeed))
    throw Error("G-code feeds must be positive");
  if (!(options.maxTipDeviation > 0.0) || !std::isfinite(options.maxTipDeviation))
    throw Error("G-code tip deviation must be a positive distance");
  if (!(options.clearance >= 0.0) || !std::isfinite(options.clearance))
    throw Error("G-code travel clearance must be a finite distance of 0 or more");
  if (!(options.safeZ >= 0.0) || !std::isfinite(options.safeZ))
    throw Error("G-code safe Z must be non-negative");
  const TableKinematics& k = options.kinematics;
  if (!finite(k.pivot) || !finite(k.partOffset) || !std::isfinite(k.singularTiltDeg) ||
      !(k.minTiltDeg <= k.maxTiltDeg))
    throw Error("invalid table kinematics");
}

// ---- Reading ----

enum Axis { kX, kY, kZ, kTilt, kC, kE, kAxes };

struct Word {
  char letter;
  double value;
};

[[noreturn]] void failAt(int line, const std::string& message) {
  throw Error("line " + std::to_string(line) + ": " + message);
}

// [+-] digits with at most one point, at least one digit: RS274's decimal, no exponent.
bool wellFormed(std::string_view s) {
  size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-'))
    ++i;
  int digits = 0, points = 0;
  for (; i < s.size(); ++i) {
    if (std::isdigit(static_cast<unsigned char>(s[i])))
      ++digits;
    else if (s[i] == '.')
      ++points;
    else
      return false;
  }
  return digits > 0 && points <= 1;
}

std::vector<Word> parseWords(const std::string& text, int line) {
  std::vector<Word> words;
  size_t i = 0;
  const size_t n = text.size();
  while (i < n) {
    const char ch = text[i];
    if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '/') { // '/': block delete, off
      ++i;
      continue;
    }
    if (ch == ';' || ch == '%' || ch == '*') // comment, tape mark, checksum: the rest goes
      break;
    if (ch == '(') {
      const size_t close = text.find(')', i);
      if (close == std::string::npos)
        failAt(line, "unclosed comment");
      i = close + 1;
      continue;
    }
    if (!std::isalpha(static_cast<unsigned char>(ch)))
      failAt(line, std::string("unexpected character '") + ch + "'");
    const char letter = char(std::toupper(static_cast<unsigned char>(ch)));
    ++i;
    while (i < n && (text[i] == ' ' || text[i] == '\t'))
      ++i;
    const size_t start = i;
    while (i < n && (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.' ||
                     text[i] == '+' || text[i] == '-'))
      ++i;
    const std::string_view number(text.data() + start, i - start);
    const auto malformed = [&] {
      failAt(line, std::string("malformed number '") + letter + std::string(number) + "'");
    };
    if (!wellFormed(number))
      malformed();
    // std::from_chars ignores locales too, but takes no '+'.
    const std::string_view digits = number.front() == '+' ? number.substr(1) : number;
    double value = 0.0;
    const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), value,
                                        std::chars_format::fixed);
    if (result.ec != std::errc() || result.ptr != digits.data() + digits.size())
      malformed();
    words.push_back({letter, value});
    if (letter == 'M' && (value == 117.0 || value == 118.0)) // a message: free text follows
      break;
  }
  return words;
}

// G and M numbers in tenths: G38.2 -> 382; -1 (no code understood) for absurd numbers.
int code(double value) {
  return std::abs(value) < 1e6 ? int(std::lround(value * 10.0)) : -1;
}

// RS274's other motion modes (arcs, splines, threading, probing, canned cycles, G80): their
// axis words are not straight moves.
bool otherMotion(int code) {
  switch (code) {
  case 20:
  case 30:
  case 50:
  case 51:
  case 52:
  case 330:
  case 331:
  case 730:
  case 760:
    return true;
  default:
    return (code >= 382 && code <= 385) || (code >= 800 && code <= 890 && code % 10 == 0);
  }
}

} // namespace

char tiltLetter(TableAxes axes) {
  return axes == TableAxes::AC ? 'A' : 'B';
}

Eigen::Matrix3d tableRotation(double tiltDeg, double cDeg, TableAxes axes) {
  return tiltRotation(tiltDeg, axes) * cRotation(cDeg);
}

Eigen::Vector3d tableToMachine(const Eigen::Vector3d& partPoint, double tiltDeg, double cDeg,
                               const TableKinematics& kinematics) {
  return kinematics.pivot +
         tableRotation(tiltDeg, cDeg, kinematics.axes) * (partPoint + kinematics.partOffset);
}

Eigen::Vector3d machineToTable(const Eigen::Vector3d& machinePoint, double tiltDeg, double cDeg,
                               const TableKinematics& kinematics) {
  return tableRotation(tiltDeg, cDeg, kinematics.axes).transpose() *
             (machinePoint - kinematics.pivot) -
         kinematics.partOffset;
}

Eigen::Vector3d directionToMachine(const Eigen::Vector3d& partDirection, double tiltDeg,
                                   double cDeg, const TableKinematics& kinematics) {
  return tableRotation(tiltDeg, cDeg, kinematics.axes) * partDirection;
}

Eigen::Vector3d directionToTable(const Eigen::Vector3d& machineDirection, double tiltDeg,
                                 double cDeg, const TableKinematics& kinematics) {
  return tableRotation(tiltDeg, cDeg, kinematics.axes).transpose() * machineDirection;
}

TablePose tablePose(const Eigen::Vector3d& point, const Eigen::Vector3d& direction,
                    const TablePose& previous, const TableKinematics& kinematics) {
  const double length = direction.norm();
  if (!finite(point) || !std::isfinite(length) || !(length > 0.0))
    throw Error("tool-path sample with a non-finite point or a zero direction");
  const Eigen::Vector3d t = direction / length;
  const TableAxes axes = kinematics.axes;
  const double horizontal = std::hypot(t.x(), t.y());
  const double tiltMagnitude = degrees(std::atan2(horizontal, t.z()));

  TablePose pose;
  if (horizontal == 0.0 || tiltMagnitude < kinematics.singularTiltDeg) {
    pose.c = previous.c;
    pose.tilt = tiltFor(cRotation(pose.c) * t, axes);
    pose.held = true;
  } else {
    // C turns t's horizontal part onto the direction the positive tilt raises to +Z: +Y for A
    // (Rx(A) takes +Y up), -X for B (Ry(B) takes -X up). The other solution is 180 degrees on.
    const double azimuth = degrees(std::atan2(t.y(), t.x()));
    const double c0 = (axes == TableAxes::AC ? 90.0 : 180.0) - azimuth;
    std::array<double, 2> c{}, tilt{};
    std::array<bool, 2> inside{};
    for (int k = 0; k < 2; ++k) {
      const double target = c0 + 180.0 * k;
      c[k] = previous.c + std::remainder(target - previous.c, 360.0);
      tilt[k] = tiltFor(cRotation(c[k]) * t, axes);
      inside[k] = tilt[k] >= kinematics.minTiltDeg && tilt[k] <= kinematics.maxTiltDeg;
    }
    int pick = 0;
    const double dc0 = std::abs(c[0] - previous.c), dc1 = std::abs(c[1] - previous.c);
    if (inside[0] != inside[1])
      pick = inside[0] ? 0 : 1;
    else if (std::abs(dc0 - dc1) > kTieDeg)
      pick = dc0 < dc1 ? 0 : 1;
    else
      pick = std::abs(tilt[0] - previous.tilt) <= std::abs(tilt[1] - previous.tilt) ? 0 : 1;
    pose.c = c[pick];
    pose.tilt = tilt[pick];
  }
  pose.beyondLimits = pose.tilt < kinematics.minTiltDeg || pose.tilt > kinematics.maxTiltDeg;
  pose.errorDeg =
      angleBetween(directionToTable(Eigen::Vector3d::UnitZ(), pose.tilt, pose.c, kinematics), t);
  const Eigen::Vector3d m = tableToMachine(point, pose.tilt, pose.c, kinematics);
  pose.x = m.x();
  pose.y = m.y();
  pose.z = m.z();
  return pose;
}

namespace {

// Where the tip is (part frame) at fraction s of the machine's linear move from pose pa to pose
// pb, and the nozzle's axis there when asked.
Eigen::Vector3d tipAlong(const TablePose& pa, const TablePose& pb, double s,
                         const TableKinematics& k, Eigen::Vector3d* axis = nullptr) {
  const double tilt = pa.tilt + s * (pb.tilt - pa.tilt), c = pa.c + s * (pb.c - pa.c);
  if (axis)
    *axis = directionToTable(Eigen::Vector3d::UnitZ(), tilt, c, k);
  const Eigen::Vector3d m(pa.x + s * (pb.x - pa.x), pa.y + s * (pb.y - pa.y),
                          pa.z + s * (pb.z - pa.z));
  return machineToTable(m, tilt, c, k);
}

// How far the tip travels over the part (mm) and the nozzle's axis turns (degrees) on the
// machine's linear move from pose pa to pose pb, measured along `pieces` pieces of it.
std::pair<double, double> travelAndTurn(const TablePose& pa, const TablePose& pb,
                                        const TableKinematics& k, int pieces) {
  double travel = 0.0, turned = 0.0;
  Eigen::Vector3d axis0;
  Eigen::Vector3d tip0 = tipAlong(pa, pb, 0.0, k, &axis0);
  for (int j = 1; j <= pieces; ++j) {
    Eigen::Vector3d axis1;
    const Eigen::Vector3d tip1 = tipAlong(pa, pb, double(j) / pieces, k, &axis1);
    travel += (tip1 - tip0).norm();
    turned += angleBetween(axis0, axis1);
    tip0 = tip1;
    axis0 = axis1;
  }
  return {travel, turned};
}

// How far the tip strays from the segment a-b (part frame) at the quarters of the machine's
// move from pose pa to pose pb: the axes move linearly while the table turns, so the tip sweeps
// an arc about the pivot instead of the segment (and, where C turns fast, not one arc alone).
double tipDeviation(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const TablePose& pa,
                    const TablePose& pb, const TableKinematics& k) {
  double most = 0.0;
  for (const double s : {0.25, 0.5, 0.75})
    most = std::max(most, squaredDistanceToSegment(tipAlong(pa, pb, s, k), a, b));
  return std::sqrt(most);
}

// Whether the head enters what `headWithin` tells of on the machine's linear move
// from pose pa to pose pb. Where the head at pa is farther than any of its points can move on
// the way (the tip's travel and the turn of the table about the pivot, at the head's reach), it
// does not; else the move is stepped at a quarter degree of the nozzle's turn and a quarter
// millimetre of the tip's travel (finer than the verification's), both ends left out (the
// samples' own poses are theirs to check).
bool meetsAlong(const TablePose& pa, const TablePose& pb, const TableKinematics& k,
                const GcodeOptions& o) {
  Eigen::Vector3d axis0;
  const Eigen::Vector3d tip0 = tipAlong(pa, pb, 0.0, k, &axis0);
  const double turn = radians(std::abs(pb.tilt - pa.tilt) + std::abs(pb.c - pa.c));
  const double moves = std::hypot(pb.x - pa.x, pb.y - pa.y, pb.z - pa.z) +
                       turn * ((tip0 + k.partOffset).norm() + o.headReach);
  if (!o.headWithin(tip0, axis0, moves))
    return false;
  const auto [travel, turned] = travelAndTurn(pa, pb, k, 8);
  const int steps = std::max({2, int(std::ceil(travel / 0.25)), int(std::ceil(turned / 0.25))});
  for (int j = 1; j < steps; ++j) {
    Eigen::Vector3d axis;
    const Eigen::Vector3d tip = tipAlong(pa, pb, double(j) / steps, k, &axis);
    if (o.headWithin(tip, axis, 0.0))
      return true;
  }
  return false;
}

// Whether the head meets the beads laid before sample `before` (headIntoPart) on the machine's
// linear move from pose pa to pose pb: stepped as the verification steps a move (eight pieces
// of it measured where the table turns), both ends left out.
bool meetsPartAlong(const TablePose& pa, const TablePose& pb, const TableKinematics& k,
                    const GcodeOptions& o, int64_t before) {
  constexpr double kStepMm = 1.0, kStepDeg = 1.0;
  const int pieces =
      std::max(std::abs(pb.tilt - pa.tilt), std::abs(pb.c - pa.c)) > kStepDeg ? 8 : 1;
  const auto [travel, turned] = travelAndTurn(pa, pb, k, pieces);
  const int steps =
      std::max({1, int(std::ceil(travel / kStepMm)), int(std::ceil(turned / kStepDeg))});
  constexpr int kRun = 4;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> run;
  for (int j0 = 1; j0 < steps; j0 += kRun) {
    run.clear();
    for (int j = j0; j < std::min(steps, j0 + kRun); ++j) {
      Eigen::Vector3d axis;
      const Eigen::Vector3d tip = tipAlong(pa, pb, double(j) / steps, k, &axis);
      run.emplace_back(tip, axis);
    }
    if (o.headIntoPart(run, before))
      return true;
  }
  return false;
}

} // namespace

std::vector<TablePose> posesAlong(const Eigen::Vector3d& a, const TablePose& pa,
                                  const Eigen::Vector3d& b, const TablePose& pb,
                                  const TableKinematics& k, double maxDeviation) {
  if (tipDeviation(a, b, pa, pb, k) <= maxDeviation)
    return {pb};
  // The rotary axes turn evenly over the pieces and each piece's end puts its point of the
  // segment under the nozzle: that holds through the vertical too, where C may turn far for a
  // small step of the direction. Halved until every piece keeps the tip within the deviation.
  std::vector<TablePose> poses;
  for (int pieces = 2; pieces <= 256; pieces *= 2) {
    poses.clear();
    bool within = true;
    TablePose before = pa;
    Eigen::Vector3d from = a;
    for (int j = 1; j <= pieces; ++j) {
      const double s = double(j) / pieces;
      TablePose pose = pb;
      const Eigen::Vector3d p = a + s * (b - a);
      if (j < pieces) {
        pose.tilt = pa.tilt + s * (pb.tilt - pa.tilt);
        pose.c = pa.c + s * (pb.c - pa.c);
        const Eigen::Vector3d m = tableToMachine(p, pose.tilt, pose.c, k);
        pose.x = m.x();
        pose.y = m.y();
        pose.z = m.z();
      }
      within = within && tipDeviation(from, p, before, pose, k) <= maxDeviation;
      poses.push_back(pose);
      before = pose;
      from = p;
    }
    if (within)
      break;
  }
  return poses;
}

GcodeStats writeTableGcode(std::ostream& out, const std::vector<GcodeSample>& samples,
                           const GcodeOptions& options) {
  checkOptions(options);
  const TableKinematics& k = options.kinematics;
  const char tilt = tiltLetter(k.axes);
  const char e = char(std::toupper(static_cast<unsigned char>(options.extrusionLetter)));
  LineWriter w(out, options.decimals);

  for (std::string_view rest = options.header; !rest.empty();) {
    const size_t end = rest.find('\n');
    w.comment(rest.substr(0, end));
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
  }
  w.text(k.axes == TableAxes::AC ? "; A-C table: machine = pivot + Rx(A) Rz(C) (part + offset)"
                                 : "; B-C table: machine = pivot + Ry(B) Rz(C) (part + offset)")
      .end();
  w.text("; pivot");
  w.word('X', k.pivot.x()).word('Y', k.pivot.y()).word('Z', k.pivot.z());
  w.text(", part offset");
  w.word('X', k.partOffset.x()).word('Y', k.partOffset.y()).word('Z', k.partOffset.z()).end();
  w.text("G21 G90").end();
  w.text("M82").end();
  w.text("G92").word(e, 0.0).end();

  GcodeStats stats;
  TablePose previous;
  // The ball about the pivot that holds the plate and what is printed so far (with a bead's
  // margin): the part turns within it.
  double ball = 0.0;
  for (const Eigen::Vector3d& p : options.keepClear)
    ball = std::max(ball, (p + k.partOffset).norm());
  constexpr double kBeadMargin = 1.0;
  double extruded = 0.0;
  double feed = std::numeric_limits<double>::quiet_NaN(); // the modal F last written
  const auto writeFeed = [&](double f) {
    if (!(f == feed)) {
      w.word('F', f);
      feed = f;
    }
  };
  // A sample the tilt cannot reach is left out, as the robot leaves out one it has no pose for:
  // its path ends before it and resumes after it with a travel. Never a move beyond the axis'
  // travel, which a controller refuses mid-print. Whether a sample is beyond does not depend on
  // the pose before it (tablePose takes a solution within the travel when either is).
  const size_t n = samples.size();
  std::vector<uint8_t> beyond(n, 0), skip(n, 0);
  for (size_t i = 0; i < n; ++i)
    beyond[i] = tablePose(samples[i].point, samples[i].direction, TablePose{}, k).beyondLimits;
  for (size_t i = 0; i < n; ++i) {
    // A piece of one sample between them lays no bead: left out too.
    const bool after = i > 0 && beyond[i - 1], before = i + 1 < n && beyond[i + 1];
    const bool starts = i == 0 || samples[i].travelBefore || after;
    const bool ends = i + 1 == n || samples[i + 1].travelBefore || before;
    skip[i] = beyond[i] || (starts && ends && (after || before));
  }
  // Each sample's pose, continuous with the one written before it: it follows from the samples
  // alone (not from which moves are printed). A move into a sample that follows the one written
  // before it on its path is a printing move; a travel leads to any other.
  std::vector<TablePose> poses(n);
  std::vector<uint8_t> printing(n, 0);
  for (size_t i = 0, before = n; i < n; ++i) {
    if (skip[i])
      continue;
    poses[i] = tablePose(samples[i].point, samples[i].direction,
                         before < n ? poses[before] : TablePose{}, k);
    printing[i] = i > 0 && !samples[i].travelBefore && !skip[i - 1];
    before = i;
  }
  // What the head would meet on each printing move as the machine makes it (its pieces, each a
  // linear turn of the table): the cell first, then the printed part; each move on its own, in
  // parallel.
  enum : uint8_t { kClear, kMeetsCell, kMeetsPart };
  std::vector<uint8_t> meets(n, kClear);
  if (options.headWithin || options.headIntoPart)
    tbb::parallel_for(size_t(1), n, [&](size_t i) {
      if (!printing[i])
        return;
      const std::vector<TablePose> along =
          posesAlong(samples[i - 1].point, poses[i - 1], samples[i].point, poses[i], k,
                     options.maxTipDeviation);
      auto any = [&](const auto& meetsOn) {
        const TablePose* from = &poses[i - 1];
        for (const TablePose& to : along) {
          if (meetsOn(*from, to))
            return true;
          from = &to;
        }
        return false;
      };
      if (options.headWithin &&
          any([&](const TablePose& a, const TablePose& b) { return meetsAlong(a, b, k, options); }))
        meets[i] = kMeetsCell;
      else if (options.headIntoPart && any([&](const TablePose& a, const TablePose& b) {
                 return meetsPartAlong(a, b, k, options, int64_t(i));
               }))
        meets[i] = kMeetsPart;
    });
  for (size_t i = 0; i < n; ++i) {
    const GcodeSample& s = samples[i];
    if (!std::isfinite(s.extrusion))
      throw Error("tool-path sample " + std::to_string(i) + " with a non-finite extrusion");
    ++stats.samples;
    const bool pathStarts = i == 0 || s.travelBefore;
    if (skip[i]) {
      if (beyond[i] && stats.beyondLimits++ == 0)
        stats.firstBeyondLimit = int64_t(i);
      ++stats.leftOut;
      if (stats.leftOutAt.size() < GcodeStats::kLocations)
        stats.leftOutAt.push_back(s.point);
      if (!pathStarts)
        stats.leftOutExtrusion += s.extrusion;
      continue;
    }
    const TablePose& pose = poses[i];
    if (!pathStarts && skip[i - 1])
      stats.leftOutExtrusion += s.extrusion; // the bead into it, from a sample left out
    bool travel = !printing[i];
    // The pieces again where the move is printed (kept for no move: the checks above need them
    // for every printing move at once, in parallel).
    std::vector<TablePose> along;
    if (!travel && meets[i] != kClear) {
      // Not printed: a travel leads to the sample instead.
      travel = true;
      const bool cell = meets[i] == kMeetsCell;
      ++(cell ? stats.headBreaks : stats.partBreaks);
      std::vector<Eigen::Vector3d>& at = cell ? stats.headBreaksAt : stats.partBreaksAt;
      if (at.size() < GcodeStats::kLocations)
        at.push_back(s.point);
      stats.leftOutExtrusion += s.extrusion;
    } else if (!travel) {
      along = posesAlong(samples[i - 1].point, previous, s.point, pose, k, options.maxTipDeviation);
    }
    if (pose.held) {
      ++stats.held;
      stats.maxHeldErrorDeg = std::max(stats.maxHeldErrorDeg, pose.errorDeg);
    }
    if (travel) {
      ++stats.paths;
      w.text("; path ").integer(stats.paths);
      w.end();
      // Back along the printing direction, up above the ball the part turns in, across and
      // round there, down to above the next sample and onto it.
      const double c = options.clearance;
      const double safe = std::max({k.pivot.z() + ball + kBeadMargin + options.safeZ, pose.z + c,
                                    stats.paths == 1 ? pose.z + c : previous.z + c});
      if (stats.paths > 1) {
        w.text("G0").word('Z', previous.z + c);
        writeFeed(options.travelFeed);
        w.text(" ; travel: retract").end();
      }
      w.text("G0").word('Z', safe);
      writeFeed(options.travelFeed);
      w.text(" ; travel: clear of the part").end();
      w.text("G0").word('X', pose.x).word('Y', pose.y).word(tilt, pose.tilt).word('C', pose.c);
      w.text(" ; travel").end();
      w.text("G0").word('Z', pose.z + c).text(" ; travel: above the next path").end();
      w.text("G0").word('Z', pose.z).end();
    } else {
      stats.maxTiltStepDeg = std::max(stats.maxTiltStepDeg, std::abs(pose.tilt - previous.tilt));
      stats.maxCStepDeg = std::max(stats.maxCStepDeg, std::abs(pose.c - previous.c));
      const size_t pieces = along.size();
      stats.movesSplit += pieces > 1;
      stats.piecesAdded += int64_t(pieces - 1);
      for (size_t j = 0; j + 1 < pieces; ++j) {
        const TablePose& a = along[j];
        w.text("G1").word('X', a.x).word('Y', a.y).word('Z', a.z).word(tilt, a.tilt);
        w.word('C', a.c).word(e, extruded + s.extrusion * double(j + 1) / double(pieces));
        writeFeed(options.printFeed);
        w.text(" ; along").end();
      }
      extruded += s.extrusion;
      w.text("G1").word('X', pose.x).word('Y', pose.y).word('Z', pose.z);
      w.word(tilt, pose.tilt).word('C', pose.c).word(e, extruded);
      writeFeed(options.printFeed);
      w.end();
    }
    ball = std::max(ball, (s.point + k.partOffset).norm());
    previous = pose;
  }
  stats.extrusion = extruded;
  w.text("M2").end();
  return stats;
}

std::vector<GcodeMove> readGcode(std::istream& in, const GcodeOptions& options) {
  checkOptions(options);
  const char tilt = tiltLetter(options.kinematics.axes);
  const char e = char(std::toupper(static_cast<unsigned char>(options.extrusionLetter)));
  const auto axisOf = [&](char letter) -> int {
    switch (letter) {
    case 'X':
      return kX;
    case 'Y':
      return kY;
    case 'Z':
      return kZ;
    case 'C':
      return kC;
    default:
      return letter == tilt ? kTilt : letter == e ? kE : -1;
    }
  };

  std::array<double, kAxes> program{}; // in the program's coordinates (mm)
  std::array<double, kAxes> offset{};  // machine - program, from G92
  double feed = 0.0;
  bool absolute = true, absoluteE = true, inches = false;
  int motion = -1; // 0 or 1 for G0/G1, -1 before either or in a mode not followed

  std::vector<GcodeMove> moves;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    const std::vector<Word> words = parseWords(text, line);
    bool other = false, setPosition = false;
    for (const Word& word : words) {
      if (word.letter == 'G') {
        switch (code(word.value)) {
        case 0:
          motion = 0;
          break;
        case 10:
          motion = 1;
          break;
        case 200:
          inches = true;
          break;
        case 210:
          inches = false;
          break;
        case 900:
          absolute = absoluteE = true;
          break;
        case 910:
          absolute = absoluteE = false;
          break;
        case 920:
          setPosition = true;
          break;
        default:
          if (otherMotion(code(word.value)))
            motion = -1;
          else
            other = true;
        }
      } else if (word.letter == 'M') {
        if (code(word.value) == 820)
          absoluteE = true;
        else if (code(word.value) == 830)
          absoluteE = false;
        else
          other = true;
      }
    }
    if (other)
      continue;

    std::array<bool, kAxes> given{};
    std::array<double, kAxes> value{};
    bool any = false;
    for (const Word& word : words) {
      if (word.letter == 'F') {
        feed = inches ? word.value * 25.4 : word.value;
        continue;
      }
      const int axis = axisOf(word.letter);
      if (axis < 0)
        continue;
      const bool linear = axis != kTilt && axis != kC;
      given[size_t(axis)] = true;
      value[size_t(axis)] = linear && inches ? word.value * 25.4 : word.value;
      any = true;
    }
    if (setPosition) {
      // The machine stays; the program's coordinates of the axes given change.
      for (int a = 0; a < kAxes; ++a)
        if (given[size_t(a)]) {
          offset[size_t(a)] += program[size_t(a)] - value[size_t(a)];
          program[size_t(a)] = value[size_t(a)];
        }
      continue;
    }
    if (!any || motion < 0)
      continue;
    for (int a = 0; a < kAxes; ++a) {
      if (!given[size_t(a)])
        continue;
      const bool relative = a == kE ? !absoluteE : !absolute;
      program[size_t(a)] = relative ? program[size_t(a)] + value[size_t(a)] : value[size_t(a)];
    }
    GcodeMove move;
    move.line = line;
    move.rapid = motion == 0;
    move.x = program[kX] + offset[kX];
    move.y = program[kY] + offset[kY];
    move.z = program[kZ] + offset[kZ];
    move.tilt = program[kTilt] + offset[kTilt];
    move.c = program[kC] + offset[kC];
    move.e = program[kE] + offset[kE];
    move.feed = feed;
    if (const size_t semicolon = text.find(';'); semicolon != std::string::npos) {
      const size_t start = text.find_first_not_of(' ', semicolon + 1);
      move.travel = start != std::string::npos && text.compare(start, 6, "travel") == 0;
      move.along = start != std::string::npos && text.compare(start, 5, "along") == 0;
    }
    moves.push_back(move);
  }
  return moves;
}

} // namespace accrete::core
