// The URScript reader: what writeUrScript writes, the usual forms of moves, and errors by line.
#include "accrete/core/errors.h"
#include "accrete/core/plan_io.h"
#include "accrete/core/robot_poses.h"
#include "accrete/core/urscript.h"

#include <gtest/gtest.h>

#include <sstream>

using namespace accrete;

namespace {

core::UrScriptProgram read(const std::string& text) {
  std::istringstream in(text);
  return core::readUrScript(in, "test.script");
}

std::string errorOf(const std::string& text) {
  try {
    read(text);
  } catch (const core::Error& e) {
    return e.describe();
  }
  return "";
}

} // namespace

TEST(UrScript, ReadsWhatThePlanWrites) {
  core::RobotPlan robot;
  for (int n = 0; n < 4; ++n) {
    robot.sample.push_back(n);
    robot.joints.push_back(core::JointVector::Constant(0.1 * n));
    robot.extruding.push_back(n == 1 || n == 2);
    robot.segmentLength.push_back(n == 0 ? 0.0 : 1.0);
    robot.segmentExtrusion.push_back(n == 1 || n == 2 ? 1.0 : 0.0);
  }
  core::RobotOptions options;
  options.extrusionOutput = 3;
  std::ostringstream out;
  core::writeUrScript(robot, options, out);
  const core::UrScriptProgram p = read(out.str());
  ASSERT_EQ(p.moves.size(), 4u);
  for (int n = 0; n < 4; ++n) {
    const core::UrScriptMove& m = p.moves[size_t(n)];
    EXPECT_EQ(m.kind, core::UrScriptMove::Kind::Joint);
    EXPECT_TRUE(m.jointTarget);
    EXPECT_LT((m.q - robot.joints[size_t(n)]).cwiseAbs().maxCoeff(), 1e-6);
    // The extruder's output is on during the extruding moves only.
    EXPECT_EQ(bool(m.digitalOut & (1u << 3)), bool(robot.extruding[size_t(n)])) << n;
  }
  EXPECT_NEAR(p.moves[1].t, 1.0 / options.printFeed, 1e-4);
  EXPECT_LT(p.moves[0].t, 0.0); // timed by speed and acceleration
  EXPECT_NEAR(p.moves[0].v, options.jointSpeed, 1e-9);
}

TEST(UrScript, EachMoveLaysWhatItsSegmentNeeds) {
  // Three printing moves of 2 mm needing a nominal bead's 2 mm, half of it and one and a half
  // (thick, thin and thicker layers).
  core::RobotPlan robot;
  const double need[4] = {0.0, 2.0, 1.0, 3.0};
  for (int n = 0; n < 4; ++n) {
    robot.sample.push_back(n);
    robot.joints.push_back(core::JointVector::Constant(0.01 * n));
    robot.extruding.push_back(n > 0);
    robot.segmentLength.push_back(n == 0 ? 0.0 : 2.0);
    robot.segmentExtrusion.push_back(need[n]);
  }
  core::RobotOptions options;
  options.printFeed = 10.0;
  for (const core::FlowControl control : {core::FlowControl::Speed, core::FlowControl::Analog}) {
    options.flowControl = control;
    options.extruderAnalogOutput = 1;
    std::ostringstream out;
    core::writeUrScript(robot, options, out);
    const core::UrScriptProgram p = read(out.str());
    ASSERT_EQ(p.moves.size(), 4u);
    for (int n = 1; n < 4; ++n) {
      const core::UrScriptMove& m = p.moves[size_t(n)];
      // What the extruder lays during the move: its rate for the move's time.
      const double rate = control == core::FlowControl::Speed
                              ? options.printFeed
                              : m.analogOut[1] * core::analogFullScale(options);
      EXPECT_NEAR(rate * m.t, need[n], 2e-3) << core::toString(control) << " move " << n;
      if (control == core::FlowControl::Speed)
        EXPECT_EQ(m.analogOut[1], 0.0); // the tool's speed does it
      else
        EXPECT_NEAR(m.t, 2.0 / options.printFeed, 1e-4); // the tool at the print feed
    }
  }
  EXPECT_DOUBLE_EQ(core::analogFullScale(options), 20.0); // twice the print feed by default
}

TEST(UrScript, APrintingMoveIsNoFasterThanTheToolAndItsJointSpeedsAreCounted) {
  // Three 2 mm printing moves: a nominal bead (0.2 s at 10 mm/s), a thousandth of one (the tool
  // would have to go 10 m/s: held to 1 m/s, 2 ms, and over-extruded), and a nominal bead while
  // the wrist turns 1 rad (5 rad/s, more than the UR5's 180 deg/s).
  core::RobotPlan robot;
  const double need[4] = {0.0, 2.0, 0.002, 2.0};
  for (int n = 0; n < 4; ++n) {
    robot.sample.push_back(n);
    core::JointVector q = core::JointVector::Constant(0.001 * n);
    q[5] = n == 3 ? 1.0 : 0.0;
    robot.joints.push_back(q);
    robot.extruding.push_back(n > 0);
    robot.segmentLength.push_back(n == 0 ? 0.0 : 2.0);
    robot.segmentExtrusion.push_back(need[n]);
  }
  core::RobotOptions options;
  options.printFeed = 10.0;
  EXPECT_NEAR(core::printingMoveSeconds(robot, options, 1), 0.2, 1e-12);
  EXPECT_NEAR(core::printingMoveSeconds(robot, options, 2), 2.0 / options.maxToolSpeed, 1e-12);
  std::ostringstream out;
  core::writeUrScript(robot, options, out);
  const core::UrScriptProgram p = read(out.str());
  ASSERT_EQ(p.moves.size(), 4u);
  EXPECT_NEAR(p.moves[2].t, 0.002, 1e-9); // to the microsecond
  const core::PrintingSpeeds speeds = core::printingSpeeds(robot, options);
  EXPECT_EQ(speeds.moves, 3);
  EXPECT_NEAR(speeds.maxToolSpeed, options.maxToolSpeed, 1e-9);
  EXPECT_NEAR(speeds.maxJointSpeed, 5.0, 1e-9);
  EXPECT_EQ(speeds.beyondJointSpeed, 1);
}

TEST(UrScript, ReadsPosesTheToolCentreAndOutputs) {
  const core::UrScriptProgram p = read("# a comment\n"
                                       "set_tcp(p[0, 0, 0.1, 0, 0, 0])\n"
                                       "set_standard_analog_out(1, 0.25)\n"
                                       "movel(p[0.1, -0.2, 0.3, 0, 0, 1.5707963267948966], "
                                       "a=1.2, v=0.05, r=0.001)\n"
                                       "movej([0, -1.57, 0, 0, 1.57, 0], 1.4, 1.05)\n"
                                       "sleep(0.5)\n");
  ASSERT_EQ(p.moves.size(), 2u);
  const core::UrScriptMove& l = p.moves[0];
  EXPECT_EQ(l.kind, core::UrScriptMove::Kind::Linear);
  EXPECT_FALSE(l.jointTarget);
  EXPECT_TRUE(l.pose.translation().isApprox(Eigen::Vector3d(100, -200, 300), 1e-9));
  EXPECT_TRUE(
      (l.pose.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-9));
  EXPECT_NEAR(l.v, 0.05, 1e-12);
  EXPECT_NEAR(l.r, 0.001, 1e-12);
  EXPECT_NEAR(l.analogOut[1], 0.25, 1e-12);
  EXPECT_TRUE(p.tcp.translation().isApprox(Eigen::Vector3d(0, 0, 100), 1e-9));
  const core::UrScriptMove& j = p.moves[1];
  EXPECT_NEAR(j.a, 1.4, 1e-12);
  EXPECT_NEAR(j.v, 1.05, 1e-12);
  EXPECT_NEAR(j.q[1], -1.57, 1e-12);
}

TEST(UrScript, BadProgramsNameTheLine) {
  EXPECT_EQ(errorOf("movej([0, 0, 0], a=1, v=1)\n"), "test.script: line 1: expected ','");
  EXPECT_EQ(errorOf("\nmovej([0, 0, 0, 0, 0, 0], w=1)\n"),
            "test.script: line 2: unknown argument 'w'");
  EXPECT_EQ(errorOf("popup(\"x\")\n"), "test.script: line 1: unsupported statement 'popup'");
  EXPECT_EQ(errorOf("x = 3\n"), "test.script: line 1: unsupported statement 'x = 3'");
  EXPECT_EQ(errorOf("set_standard_digital_out(9, True)\n"),
            "test.script: line 1: set_standard_digital_out takes an output 0..7 and True or False");
  EXPECT_EQ(errorOf("def f():\n  movej([0, 0, 0, 0, 0, 0], t=1)\n"),
            "test.script: the def block has no 'end'");
  EXPECT_EQ(errorOf("def f():\nend\n"), "test.script: the program's function f() is never called");
  EXPECT_EQ(errorOf("def f():\nend\nf()\nmovej([0, 0, 0, 0, 0, 0], t=1)\n"),
            "test.script: line 4: statement outside the program's def block");
  EXPECT_EQ(errorOf("movej(p[0, 0, 0, 0, 0, 0], t=1)\n"),
            "test.script: line 1: movej to a pose is not read; give joint angles");
  EXPECT_EQ(errorOf("movej([0, 0, 0, 0, 0, 0], a=0, v=1)\n"),
            "test.script: line 1: a move needs a positive speed and acceleration, or a time");
}
