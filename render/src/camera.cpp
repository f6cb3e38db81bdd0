#include "accrete/render/camera.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <system_error>

namespace accrete::render {
namespace {

constexpr float kDegToRad = std::numbers::pi_v<float> / 180.0f;
constexpr float kMaxElevation = 89.0f; // short of the poles, where "up" would be ill-defined

// A unit vector perpendicular to forward, close to up; falls back when they are parallel.
Eigen::Vector3f stableUp(const Eigen::Vector3f& forward, const Eigen::Vector3f& up) {
  Eigen::Vector3f side = forward.cross(up);
  if (side.squaredNorm() < 1e-12f)
    side = forward.cross(std::abs(forward.y()) < 0.9f ? Eigen::Vector3f::UnitY()
                                                      : Eigen::Vector3f::UnitX());
  return side.normalized().cross(forward).normalized();
}

Eigen::Vector3f directionFromAngles(float azimuthDeg, float elevationDeg) {
  const float az = azimuthDeg * kDegToRad, el = elevationDeg * kDegToRad;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

Eigen::AlignedBox3f usableBounds(const Eigen::AlignedBox3f& bounds) {
  if (bounds.isEmpty())
    return Eigen::AlignedBox3f(Eigen::Vector3f(-1, -1, 0), Eigen::Vector3f(1, 1, 2));
  return bounds;
}

nlohmann::json vectorJson(const Eigen::Vector3f& v) {
  return {v.x(), v.y(), v.z()};
}

Eigen::Vector3f vectorFromJson(const nlohmann::json& json, const char* key) {
  const nlohmann::json& value = json.at(key);
  if (!value.is_array() || value.size() != 3)
    throw CameraFileError(std::string("\"") + key + "\" must be an array of 3 numbers");
  Eigen::Vector3f v;
  for (int i = 0; i < 3; ++i) {
    if (!value[size_t(i)].is_number())
      throw CameraFileError(std::string("\"") + key + "\" must be an array of 3 numbers");
    v[i] = value[size_t(i)].get<float>();
    if (!std::isfinite(v[i]))
      throw CameraFileError(std::string("\"") + key + "\" holds a non-finite number");
  }
  return v;
}

float numberFromJson(const nlohmann::json& json, const char* key) {
  const nlohmann::json& value = json.at(key);
  if (!value.is_number() || !std::isfinite(value.get<double>()))
    throw CameraFileError(std::string("\"") + key + "\" must be a finite number");
  return value.get<float>();
}

} // namespace

Eigen::Vector3f Camera::forward() const {
  const Eigen::Vector3f f = target - eye;
  return f.squaredNorm() > 0.0f ? f.normalized() : Eigen::Vector3f(0, 1, 0);
}

Eigen::Vector3f Camera::trueUp() const {
  return stableUp(forward(), up);
}

Eigen::Vector3f Camera::right() const {
  return forward().cross(trueUp()).normalized();
}

Eigen::Matrix4f Camera::view() const {
  const Eigen::Vector3f f = forward(), u = trueUp(), s = f.cross(u).normalized();
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4f Camera::projection(float aspect) const {
  ACCRETE_ASSERT(nearPlane > 0.0f && farPlane > nearPlane, "camera clipping planes not set");
  const float t = 1.0f / std::tan(0.5f * fovYDegrees * kDegToRad);
  Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = -(farPlane + nearPlane) / (farPlane - nearPlane);
  m(2, 3) = -2.0f * farPlane * nearPlane / (farPlane - nearPlane);
  m(3, 2) = -1.0f;
  return m;
}

Eigen::Vector2f Camera::clipRange(const Eigen::AlignedBox3f& bounds) const {
  const Eigen::AlignedBox3f box = usableBounds(bounds);
  const Eigen::Vector3f f = forward();
  float nearest = std::numeric_limits<float>::max(), farthest = 0.0f;
  for (int c = 0; c < 8; ++c) {
    const float depth = f.dot(box.corner(Eigen::AlignedBox3f::CornerType(c)) - eye);
    nearest = std::min(nearest, depth);
    farthest = std::max(farthest, depth);
  }
  const float farPlaneValue = std::max(farthest * 1.05f, 1e-3f);
  // Inside the box (or right at it) the near plane cannot enclose it; keep depth precision.
  const float nearPlaneValue = std::max(nearest * 0.95f, farPlaneValue * 1e-4f);
  return {nearPlaneValue, farPlaneValue};
}

Eigen::Matrix4f Camera::projection(float aspect, const Eigen::AlignedBox3f& bounds) const {
  if (nearPlane > 0.0f && farPlane > nearPlane)
    return projection(aspect);
  Camera withPlanes = *this;
  const Eigen::Vector2f range = clipRange(bounds);
  withPlanes.nearPlane = range.x();
  withPlanes.farPlane = range.y();
  return withPlanes.projection(aspect);
}

Camera Camera::fit(const Eigen::AlignedBox3f& bounds, float azimuthDeg, float elevationDeg,
                   float aspect, float fovYDegrees) {
  const Eigen::AlignedBox3f box = usableBounds(bounds);
  Camera camera;
  camera.fovYDegrees = fovYDegrees;
  camera.up = Eigen::Vector3f::UnitZ();
  camera.target = box.center();

  const Eigen::Vector3f toEye = directionFromAngles(azimuthDeg, elevationDeg);
  const Eigen::Vector3f forward = -toEye;
  const Eigen::Vector3f up = stableUp(forward, camera.up);
  const Eigen::Vector3f right = forward.cross(up).normalized();

  // A little margin so the model does not touch the frame.
  const float tanY = 0.9f * std::tan(0.5f * fovYDegrees * kDegToRad);
  const float tanX = tanY * std::max(aspect, 1e-3f);
  // The eye sits at target + d * toEye. A corner q (relative to the target) is in view when
  // |q.right| <= tanX * depth and |q.up| <= tanY * depth, with depth = d - q.toEye.
  float distance = 0.0f;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3f q = box.corner(Eigen::AlignedBox3f::CornerType(c)) - camera.target;
    const float needed = std::max(std::abs(q.dot(right)) / tanX, std::abs(q.dot(up)) / tanY);
    distance = std::max(distance, needed + q.dot(toEye));
  }
  // Keep the eye outside the bounding sphere, so the near plane stays in front of the model.
  distance = std::max(distance, 1.05f * 0.5f * box.diagonal().norm());
  camera.eye = camera.target + distance * toEye;
  return camera;
}

float Camera::azimuthDegrees() const {
  const Eigen::Vector3f d = eye - target;
  return std::atan2(d.y(), d.x()) / kDegToRad;
}

float Camera::elevationDegrees() const {
  const Eigen::Vector3f d = eye - target;
  return std::atan2(d.z(), std::hypot(d.x(), d.y())) / kDegToRad;
}

void Camera::orbit(float deltaAzimuthDeg, float deltaElevationDeg) {
  const float elevation =
      std::clamp(elevationDegrees() + deltaElevationDeg, -kMaxElevation, kMaxElevation);
  eye = target + distance() * directionFromAngles(azimuthDegrees() + deltaAzimuthDeg, elevation);
  up = Eigen::Vector3f::UnitZ();
}

void Camera::pan(float dxFraction, float dyFraction) {
  const float viewHeight = 2.0f * distance() * std::tan(0.5f * fovYDegrees * kDegToRad);
  const Eigen::Vector3f shift = viewHeight * (dxFraction * right() + dyFraction * trueUp());
  eye += shift;
  target += shift;
}

void Camera::zoom(float factor) {
  const float d = std::max(distance() * factor, 1e-3f);
  eye = target - d * forward();
  // Stored planes belong to the old distance; scale them along.
  if (nearPlane > 0.0f && farPlane > nearPlane) {
    nearPlane *= factor;
    farPlane *= factor;
  }
}

nlohmann::json Camera::toJson() const {
  nlohmann::json json = {{"eye", vectorJson(eye)},
                         {"target", vectorJson(target)},
                         {"up", vectorJson(up)},
                         {"fovYDegrees", fovYDegrees}};
  if (nearPlane > 0.0f && farPlane > nearPlane) {
    json["near"] = nearPlane;
    json["far"] = farPlane;
  }
  return json;
}

Camera Camera::fromJson(const nlohmann::json& json) {
  if (!json.is_object())
    throw CameraFileError("a camera must be a JSON object");
  static const std::array<const char*, 6> kKeys = {"eye",         "target", "up",
                                                   "fovYDegrees", "near",   "far"};
  for (const auto& [key, value] : json.items())
    if (std::find(kKeys.begin(), kKeys.end(), key) == kKeys.end())
      throw CameraFileError("unknown key \"" + key + "\"");
  for (const char* key : {"eye", "target"})
    if (!json.contains(key))
      throw CameraFileError(std::string("missing \"") + key + "\"");

  Camera camera;
  camera.eye = vectorFromJson(json, "eye");
  camera.target = vectorFromJson(json, "target");
  if (json.contains("up"))
    camera.up = vectorFromJson(json, "up");
  if (json.contains("fovYDegrees"))
    camera.fovYDegrees = numberFromJson(json, "fovYDegrees");
  if (json.contains("near") != json.contains("far"))
    throw CameraFileError("\"near\" and \"far\" must be given together");
  if (json.contains("near")) {
    camera.nearPlane = numberFromJson(json, "near");
    camera.farPlane = numberFromJson(json, "far");
    if (!(camera.nearPlane > 0.0f && camera.farPlane > camera.nearPlane))
      throw CameraFileError("\"near\" and \"far\" must satisfy 0 < near < far");
  }

  if ((camera.eye - camera.target).norm() <= 0.0f)
    throw CameraFileError("\"eye\" and \"target\" must differ");
  if (camera.up.norm() <= 0.0f)
    throw CameraFileError("\"up\" must not be zero");
  if (!(camera.fovYDegrees > 0.0f && camera.fovYDegrees < 180.0f))
    throw CameraFileError("\"fovYDegrees\" must lie between 0 and 180");
  return camera;
}

Camera loadCamera(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw CameraFileError("cannot open the camera file", file);
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    // Drop nlohmann's "[json.exception.parse_error.101] " prefix; keep the position.
    std::string what = e.what();
    const size_t bracket = what.find("] ");
    if (what.rfind("[json.exception", 0) == 0 && bracket != std::string::npos)
      what = what.substr(bracket + 2);
    std::replace(what.begin(), what.end(), '\n', ' ');
    throw CameraFileError("not valid JSON: " + what, file);
  }
  try {
    return Camera::fromJson(json);
  } catch (const CameraFileError& e) {
    throw CameraFileError(std::string("not a camera: ") + e.what(), file);
  }
}

void saveCamera(const Camera& camera, const std::filesystem::path& path) {
  const std::string file = path.string();
  // Write beside the target and rename, so a failed write never leaves half a file.
  std::filesystem::path temporary = path;
  temporary += ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out)
      throw CameraFileError("cannot write the camera file", file);
    out << camera.toJson().dump(2) << '\n';
    out.flush();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      throw CameraFileError("cannot write the camera file", file);
    }
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary, error);
    throw CameraFileError("cannot write the camera file: " + error.message(), file);
  }
}

} // namespace accrete::render
