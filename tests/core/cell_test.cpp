#include "accrete/core/cell_file.h"
#include "accrete/core/cell_model.h"
#include "accrete/core/errors.h"
#include "accrete/core/print_head.h"

#include <gtest/gtest.h>

#include <string>

using namespace accrete;

namespace {

// The message applyCellJson throws for `text`, or "" when it reads.
std::string refusal(const std::string& text) {
  core::PlanOptions options;
  try {
    core::applyCellJson(text, "cell.json", options);
  } catch (const core::Error& e) {
    return e.describe();
  }
  return {};
}

core::Platform square(double half) {
  core::Platform p;
  p.outline = {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
  return p;
}

} // namespace

TEST(CellFile, GivenKeysReplaceTheOptionsAndTheRestStay) {
  core::PlanOptions options;
  const core::PlanOptions defaults;
  core::applyCellJson(R"({"plate": {"size_mm": [60, 50], "thickness_mm": 3},
                          "adapter": {"offset_mm": 80},
                          "nozzle": {"tip_mm": [420, 40, 430], "axis": [0, 0, -2]},
                          "head": {"heater_block_mm": [18, 10]}})",
                      "cell.json", options);
  ASSERT_TRUE(options.platform.size.has_value());
  EXPECT_EQ(*options.platform.size, Eigen::Vector2d(60, 50));
  EXPECT_EQ(options.platform.thickness, 3.0);
  EXPECT_EQ(options.robot.cell.adapter.offset, 80.0);
  EXPECT_EQ(options.robot.cell.adapter.radius, defaults.robot.cell.adapter.radius);
  EXPECT_EQ(options.robot.cell.nozzleTip, Eigen::Vector3d(420, 40, 430));
  EXPECT_EQ(options.robot.cell.nozzleAxis, Eigen::Vector3d(0, 0, -1));
  EXPECT_EQ(options.toolpaths.nozzle.blockWidth, 18.0);
  EXPECT_EQ(options.toolpaths.nozzle.blockHeight, 10.0);
  EXPECT_EQ(options.toolpaths.nozzle.coneLength, defaults.toolpaths.nozzle.coneLength);
  // "auto" gives the automatic plate back.
  core::applyCellJson(R"({"plate": {"size_mm": "auto"}})", "cell.json", options);
  EXPECT_FALSE(options.platform.size.has_value());
}

TEST(CellFile, AnUnknownKeyOrABadValueIsNamedAndChangesNothing) {
  EXPECT_EQ(refusal(R"({"plate": {"size": [60, 50]}})"), "cell.json: plate.size: unknown key");
  EXPECT_EQ(refusal(R"({"table": {}})"), "cell.json: table: unknown key");
  EXPECT_EQ(refusal(R"({"plate": {"size_mm": [60, -1]}})"),
            "cell.json: plate.size_mm: expected 2 positive numbers");
  EXPECT_EQ(refusal(R"({"nozzle": {"axis": [0, 0, 0]}})"),
            "cell.json: nozzle.axis: expected a direction, not zero");
  EXPECT_EQ(refusal(R"({"adapter": {"radius_mm": "wide"}})"),
            "cell.json: adapter.radius_mm: expected a positive number");
  EXPECT_EQ(refusal(R"({"nozzle": {"cone_half_angle_deg": 95}})"),
            "cell.json: nozzle.cone_half_angle_deg: expected below 90 degrees");
  EXPECT_EQ(refusal(R"([1, 2])"), "cell.json: expected a JSON object");
  EXPECT_EQ(refusal("{").rfind("cell.json: not JSON", 0), 0u);
  // A refused file leaves the options as they were, even for the keys before the bad one.
  core::PlanOptions options;
  EXPECT_THROW(core::applyCellJson(R"({"adapter": {"offset_mm": 90}, "head": {"x": 1}})",
                                   "cell.json", options),
               core::Error);
  EXPECT_EQ(options.robot.cell.adapter.offset, core::PlanOptions{}.robot.cell.adapter.offset);
}

TEST(CellModel, TheAdapterStandsUnderThePlateAndTheHeadMeetsEitherWhereItDoes) {
  // A plate 20 mm square on an adapter 60 mm out: the adapter narrows to the plate's 10 mm.
  const core::CellModel cell = core::cellModel(square(10.0), core::AdapterOptions{60.0, 31.5});
  ASSERT_TRUE(cell.adapter.has_value());
  EXPECT_DOUBLE_EQ(cell.adapter->radius, 10.0);
  EXPECT_DOUBLE_EQ(cell.adapter->height, 58.0); // to the plate's bottom, 2 mm under its top
  EXPECT_DOUBLE_EQ(cell.adapter->base.z(), -60.0);
  EXPECT_DOUBLE_EQ(core::cellModel(square(40.0), {60.0, 31.5}).adapter->radius, 31.5);
  const core::PrintHead head = core::PrintHead::of(core::NozzleModel{}, 1.0);
  // Straight up over the plate: clear; tilted over it, the heater block comes down into it;
  // pointing down beside the plate's rim, the heater block meets the adapter under it, and
  // lying across under the plate, the plate.
  EXPECT_EQ(cell.headInto(head, {0, 0, 1}, {0, 0, 1}), nullptr);
  const Eigen::Vector3d tilted(std::sin(80.0 * M_PI / 180.0), 0, std::cos(80.0 * M_PI / 180.0));
  EXPECT_STREQ(cell.headInto(head, {-9, 0, 1}, tilted), "plate");
  EXPECT_EQ(cell.headInto(head, {30, 0, 1}, {0, 0, 1}), nullptr);
  EXPECT_STREQ(cell.headInto(head, {12, 0, -4}, {0, 0, -1}), "adapter");
  EXPECT_EQ(cell.headInto(head, {40, 0, -4}, {0, 0, -1}), nullptr);
  EXPECT_STREQ(cell.headInto(head, {22, 0, -10}, {-1, 0, 0}), "plate");
}

TEST(CellModel, TheRobotKeepsTheAdapterAndItsLastLinkAClearanceFromTheHead) {
  // The plate 20 mm square 60 mm out from the flange; the UR5's last link, 82.3 mm behind the
  // flange face and 45 mm in radius; 5 mm kept.
  const core::CellModel cell =
      core::cellModel(square(10.0), core::AdapterOptions{60.0, 31.5}, 82.3, 45.0, 5.0);
  ASSERT_EQ(cell.carrier.size(), 2u);
  EXPECT_DOUBLE_EQ(cell.carrier[0].radius, 10.0);
  EXPECT_DOUBLE_EQ(cell.carrier[0].b.z(), -60.0 + 58.0 - 10.0 - 5.0); // its cap 5 mm short
  EXPECT_DOUBLE_EQ(cell.carrier[1].a.z(), -60.0 - 82.3);
  const core::PrintHead head = core::PrintHead::of(core::NozzleModel{}, 1.0);
  const Eigen::Vector3d up(0, 0, 1), down(0, 0, -1);
  EXPECT_FALSE(cell.headNearCarrier(head, {0, 0, 1}, up));
  EXPECT_TRUE(cell.headNearCarrier(head, {12, 0, -4}, down)); // into the adapter
  // Pointing down 40 mm beside the plate's centre the head meets nothing, but its carriage
  // (14.1 mm in radius) passes 25.9 mm from the last link's axis: no arm holds the plate so.
  EXPECT_EQ(cell.headInto(head, {40, 0, -4}, down), nullptr);
  EXPECT_TRUE(cell.headNearCarrier(head, {40, 0, -4}, down));
  EXPECT_FALSE(cell.headNearCarrier(head, {65, 0, -4}, down)); // 50.9 mm: 45 and 5 clear
  EXPECT_TRUE(cell.headNearCarrier(head, {63, 0, -4}, down));  // 48.9 mm
  // A table's cell, or a robot's without the carrier, holds nothing of the kind.
  EXPECT_FALSE(
      core::cellModel(square(10.0), {60.0, 31.5}).headNearCarrier(head, {40, 0, -4}, down));
}
