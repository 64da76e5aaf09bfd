// A robot model of the Figure 6 sweep identified back from its own simulated run: the servo
// loop run with the swept latency and robot (fast mode, no noise, recorded), its trajectory given
// to identify::IdentifyLoop with the model of the swept robot's kind at its inner servo's rate,
// and the identified values set beside the swept ones in a paragraph of the paper report.
#pragma once

#include <Eigen/Core>
#include <string>

#include "vergence/geometry/rig.h"
#include "vergence/identify/identify.h"
#include "vergence/sim/robot.h"

namespace vergence::paper {

struct SweptRobot {
  std::string label;         // as the sweep's table names it
  double latency_s = 0.063;  // the loop's latency
  sim::RobotOptions robot;   // the swept robot (inner servo)
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), goal = Eigen::Vector3d::Zero();
  double gain = 3;  // 1/s, the run identified
  double duration_s = 6;
};

struct IdentifiedRobot {
  identify::RobotModel model = identify::RobotModel::kDelay;  // the model asked for
  identify::LoopIdentification id;
};

// Runs `swept` on `rig` (exact calibration) and identifies it: the delay model for a robot that
// follows its commands (the first-order response with feedforward), first-order for a lag,
// second-order for a second-order response.
IdentifiedRobot IdentifyBack(const geometry::Rig& rig, const SweptRobot& swept);

// The paragraph: the swept values against the identified ones with σ, the model selection, and
// k_max at the identified timing.
std::string IdentifiedRobotParagraph(const SweptRobot& swept, const IdentifiedRobot& identified);

}  // namespace vergence::paper
