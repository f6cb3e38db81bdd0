#include "accrete/core/cell_model.h"

#include "accrete/core/print_head.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace accrete::core {

const char* CellModel::headInto(const PrintHead& head, const Eigen::Vector3d& tip,
                                const Eigen::Vector3d& axis, double margin) const {
  const PrintHead::Pose pose{tip, axis, 0.0};
  const ConvexCone cone = head.cone(pose);
  const ConvexCylinder body = head.body(pose);
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  // The plate and the adapter lie below the plate's top: a head above it meets neither.
  if (std::min(cone.support(down).z(), body.support(down).z()) > plate.zMax + margin)
    return nullptr;
  const double within = margin + 1e-6; // touching: nearer than 1e-6 mm
  auto near = [&](const auto& solid) {
    return convexDistance(cone, solid, within, within) < within ||
           convexDistance(body, solid, within, within) < within;
  };
  if (near(plate))
    return "plate";
  if (adapter && near(*adapter))
    return "adapter";
  return nullptr;
}

bool CellModel::headNearCarrier(const PrintHead& head, const Eigen::Vector3d& tip,
                                const Eigen::Vector3d& axis) const {
  const PrintHead::Pose pose{tip, axis, 0.0};
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  const double lowest =
      std::min(head.cone(pose).support(down).z(), head.body(pose).support(down).z());
  for (const CarrierLink& link : carrier) {
    const double reach = link.radius + clearance;
    if (lowest > std::max(link.a.z(), link.b.z()) + reach)
      continue; // the head stays above it
    if (head.distance(ConvexSegment{link.a, link.b}, pose, reach, reach) < reach)
      return true;
  }
  return false;
}

double adapterRadiusUnder(const Platform& platform, double radius) {
  const Eigen::Vector2d c = platform.centre();
  double inside = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < platform.outline.size(); ++i) {
    const Eigen::Vector2d& a = platform.outline[i];
    const Eigen::Vector2d& b = platform.outline[(i + 1) % platform.outline.size()];
    const Eigen::Vector2d e = b - a;
    if (e.norm() > 0.0)
      inside =
          std::min(inside, std::abs(e.x() * (c.y() - a.y()) - e.y() * (c.x() - a.x())) / e.norm());
  }
  return std::max(0.0, std::min(radius, inside));
}

CellModel cellModel(const Platform& platform) {
  CellModel cell;
  cell.platform = platform;
  cell.plate = {platform.outline, -platform.thickness, 0.0};
  return cell;
}

CellModel cellModel(const Platform& platform, const AdapterOptions& adapter) {
  CellModel cell = cellModel(platform);
  const Eigen::Vector2d c = platform.centre();
  const Eigen::Vector3d face(c.x(), c.y(), -adapter.offset);
  cell.adapter = ConvexCylinder{face, Eigen::Vector3d::UnitZ(),
                                std::max(0.0, adapter.offset - platform.thickness),
                                adapterRadiusUnder(platform, adapter.radius)};
  return cell;
}

CellModel cellModel(const Platform& platform, const AdapterOptions& adapter, double linkLength,
                    double linkRadius, double clearance) {
  CellModel cell = cellModel(platform, adapter);
  const Eigen::Vector2d c = platform.centre();
  const Eigen::Vector3d face(c.x(), c.y(), -adapter.offset), axis = Eigen::Vector3d::UnitZ();
  const double radius = adapterRadiusUnder(platform, adapter.radius);
  const double length = std::max(0.0, adapter.offset - platform.thickness);
  cell.carrier = {{face, face + std::max(0.0, length - radius - clearance) * axis, radius},
                  {face - linkLength * axis, face, linkRadius}};
  cell.clearance = clearance;
  return cell;
}

} // namespace accrete::core
