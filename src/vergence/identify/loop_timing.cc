#include "vergence/identify/loop_timing.h"

namespace vergence::identify {

namespace {
nlohmann::json NumberIf(bool on, double v) { return on ? nlohmann::json(v) : nlohmann::json(); }
}  // namespace

LoopTiming TimingOfLoop(const IdentifiedLoop& loop, const stability::SampledOptions& sampled,
                        const sim::RobotOptions& robot) {
  LoopTiming t;
  t.sampled = sampled;
  t.sampled.period = loop.period;
  t.sampled.robot = SampledRobot(loop.model, loop.time_constant, loop.natural_frequency,
                                 loop.damping, loop.servo_rate);
  t.sampled = stability::WithLatency(t.sampled, loop.delay);
  t.rate_hz = 1 / loop.period;
  t.latency_s = loop.delay;
  t.robot = robot;
  sim::RobotOptions& r = t.robot;
  r.ideal = loop.model == RobotModel::kDelay && loop.servo_rate == 0;
  if (loop.servo_rate > 0) r.servo_rate_hz = loop.servo_rate;
  r.response = loop.model == RobotModel::kSecondOrder ? sim::RobotResponse::kSecondOrder
                                                      : sim::RobotResponse::kFirstOrder;
  r.feedforward = loop.model != RobotModel::kFirstOrder;
  if (loop.model == RobotModel::kFirstOrder) r.time_constant_s = loop.time_constant;
  if (loop.model == RobotModel::kSecondOrder) {
    r.natural_frequency_hz = loop.natural_frequency;
    r.damping = loop.damping;
  }
  return t;
}

nlohmann::json LoopUsedJson(const std::string& source, const IdentifiedLoop& loop,
                            const LoopTiming& timing, bool simulated) {
  nlohmann::json j = {{"source", source},
                      {"model", ToString(loop.model)},
                      {"period_s", timing.sampled.period},
                      {"latency_s", timing.latency_s},
                      {"delay_samples", timing.sampled.delay},
                      {"delay_fraction", timing.sampled.delay_fraction},
                      {"identified_gain", loop.gain},
                      {"identified_servo_rate_hz", loop.servo_rate},
                      {"robot_response_included", true},
                      {"sampled_robot", SampledRobotJson(timing.sampled.robot)}};
  if (!simulated) return j;
  const sim::RobotOptions& r = timing.robot;
  const bool first = !r.ideal && r.response == sim::RobotResponse::kFirstOrder;
  const bool second = !r.ideal && r.response == sim::RobotResponse::kSecondOrder;
  j["robot"] = {
      {"robot", r.ideal ? "ideal" : "servo"},
      {"servo_rate_hz", NumberIf(!r.ideal, r.servo_rate_hz)},
      {"robot_response", r.ideal ? nlohmann::json() : nlohmann::json(ToString(r.response))},
      {"robot_feedforward", r.ideal ? nlohmann::json() : nlohmann::json(r.feedforward)},
      {"robot_time_constant_s", NumberIf(first, r.time_constant_s)},
      {"robot_bandwidth_hz", NumberIf(second, r.natural_frequency_hz)},
      {"robot_damping", NumberIf(second, r.damping)}};
  return j;
}

nlohmann::json SampledRobotJson(const stability::RobotPlant& r) {
  const bool first = r.response == stability::PlantResponse::kFirstOrder;
  const bool second = r.response == stability::PlantResponse::kSecondOrder;
  return {{"response", stability::ToString(r.response)},
          {"time_constant_s", NumberIf(first, r.time_constant)},
          {"natural_frequency_hz", NumberIf(second, r.natural_frequency)},
          {"damping", NumberIf(second, r.damping)},
          {"servo_rate_hz", r.servo_rate},
          {"extra_latency_s", stability::ContinuousModel(r).extra_latency_s}};
}

}  // namespace vergence::identify
