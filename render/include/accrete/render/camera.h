#pragma once

#include "accrete/core/errors.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include <filesystem>
#include <string>

namespace accrete::render {

// A camera file that cannot be read or is malformed. describe() gives "<file>: <problem>".
class CameraFileError : public core::Error {
public:
  using core::Error::Error;
};

// A perspective camera in world millimetres; z is up and the model stands on z = 0.
struct Camera {
  Eigen::Vector3f eye{0.0f, -100.0f, 50.0f};
  Eigen::Vector3f target{0.0f, 0.0f, 0.0f};
  Eigen::Vector3f up{0.0f, 0.0f, 1.0f};
  float fovYDegrees = 35.0f;
  // Clipping distances; zero or negative: derived from the scene bounds at render time.
  float nearPlane = 0.0f;
  float farPlane = 0.0f;

  Eigen::Matrix4f view() const;
  // Needs nearPlane and farPlane set (> 0).
  Eigen::Matrix4f projection(float aspect) const;
  // Uses the stored planes when set, otherwise ones that just enclose bounds.
  Eigen::Matrix4f projection(float aspect, const Eigen::AlignedBox3f& bounds) const;
  // Near and far planes that enclose bounds as seen from eye, with a small margin.
  Eigen::Vector2f clipRange(const Eigen::AlignedBox3f& bounds) const;

  float distance() const { return (eye - target).norm(); }
  // Unit vectors of the view frame in world space.
  Eigen::Vector3f forward() const;
  Eigen::Vector3f right() const;
  Eigen::Vector3f trueUp() const;

  // A 3/4 view of bounds: looking at its centre from azimuthDeg (about z, 0 = from +x, -90 =
  // from -y) and elevationDeg (above the xy plane), far enough that the bounding sphere fits
  // the narrower of the vertical and horizontal fields of view at the given aspect.
  static Camera fit(const Eigen::AlignedBox3f& bounds, float azimuthDeg = -60.0f,
                    float elevationDeg = 25.0f, float aspect = 1.0f, float fovYDegrees = 35.0f);

  // GUI helpers. orbit turns the eye about the target (about world z, then up/down, kept
  // short of the poles); pan moves eye and target in the view plane by fractions of the view
  // height at the target; zoom scales the eye's distance (factor < 1 moves closer).
  void orbit(float deltaAzimuthDeg, float deltaElevationDeg);
  void pan(float dxFraction, float dyFraction);
  void zoom(float factor);
  float azimuthDegrees() const;
  float elevationDegrees() const;

  // {"eye": [x, y, z], "target": [...], "up": [...], "fovYDegrees": f, "near": f, "far": f};
  // near and far may be left out. fromJson throws CameraFileError without a file name.
  nlohmann::json toJson() const;
  static Camera fromJson(const nlohmann::json& json);
};

// Throw CameraFileError naming the file: unreadable, not JSON, or not a camera.
Camera loadCamera(const std::filesystem::path& path);
void saveCamera(const Camera& camera, const std::filesystem::path& path);

} // namespace accrete::render
