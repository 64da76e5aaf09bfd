// The identified loop (vergence.loop/1, loop_json.h) as the timing options of the analyses that
// take it: the sampled model (stability/discrete.h: period T, latency d + f samples) and the
// simulator's robot (sim/robot.h). One mapping, used by every command's --loop:
//   period, latency      T = the identified period, latency (d + f) T = the identified delay
//                        (stability::WithLatency); the simulator closes its loop at 1/T and
//                        applies each command the identified delay after its image
//   delay model          the robot follows its commands: the ideal robot when the fit was
//                        continuous, the inner servo at the fit's rate with the first-order
//                        response that feeds the command forward (v = u at each tick) otherwise
//   first-order          the inner servo's first-order lag without feedforward, v = (s - p) / τ
//                        (the identified model τ p' = s - p), τ identified
//   second-order         the inner servo's second-order response, wn and ζ identified
// The inner servo runs at the fit's servo rate, or at `robot.servo_rate_hz` (the caller's) when
// the fit modelled a continuous response. The identified gain is reported, not applied: the
// analyses' gain is the command's and M is the rig's. The sampled model's robot is the same
// response at the fit's servo rate (identify::SampledRobot, stability/sampled_plant.h).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vergence/identify/loop_json.h"
#include "vergence/sim/robot.h"
#include "vergence/stability/discrete.h"

namespace vergence::identify {

struct LoopTiming {
  stability::SampledOptions sampled;  // the caller's gains, the loop's period and latency
  double rate_hz = 0;                 // 1 / period: the simulator's loop rate
  double latency_s = 0;               // the identified delay: the simulator's latency
  sim::RobotOptions robot;            // the caller's limits, the loop's robot
};

// The timing of `loop` for analyses with gains `sampled.gain`, `sampled.integral_gain` and a
// robot's limits from `robot` (`loop` as ParseLoopJson checks it).
LoopTiming TimingOfLoop(const IdentifiedLoop& loop, const stability::SampledOptions& sampled,
                        const sim::RobotOptions& robot = {});

// What an analysis says it used: the source file, the model chosen, the period, latency and the
// identified gain, the sampled model's robot (`sampled_robot`); with `simulated` the simulator's
// robot as well.
nlohmann::json LoopUsedJson(const std::string& source, const IdentifiedLoop& loop,
                            const LoopTiming& timing, bool simulated);

// The sampled model's robot: response, its parameters (null where they do not apply), the servo
// rate and the latency it adds (a digital servo's half tick).
nlohmann::json SampledRobotJson(const stability::RobotPlant& robot);

}  // namespace vergence::identify
