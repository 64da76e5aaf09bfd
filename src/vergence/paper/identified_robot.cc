#include "vergence/paper/identified_robot.h"

#include <sstream>

#include "vergence/identify/loop_log.h"
#include "vergence/sim/servo_loop.h"
#include "vergence/util/format.h"

namespace vergence::paper {

IdentifiedRobot IdentifyBack(const geometry::Rig& rig, const SweptRobot& swept) {
  sim::ServoOptions o;
  o.latency_s = swept.latency_s;
  o.robot = swept.robot;
  o.gain = swept.gain;
  o.duration_s = swept.duration_s;
  o.record = true;
  const sim::ServoSummary run = sim::RunServo(rig, rig, swept.start, swept.goal, o);
  IdentifiedRobot out;
  const sim::RobotOptions& r = swept.robot;
  out.model = r.response == sim::RobotResponse::kSecondOrder ? identify::RobotModel::kSecondOrder
              : r.feedforward                                ? identify::RobotModel::kDelay
                                                             : identify::RobotModel::kFirstOrder;
  identify::IdentifyOptions io;
  io.model = out.model;
  io.servo_rate = r.ideal ? 0 : r.servo_rate_hz;
  out.id = identify::IdentifyLoop(identify::LoopLogOfRun(run, swept.label), io);
  return out;
}

namespace {

std::string Value(const identify::Estimate& e, const char* format, double scale) {
  if (!e.identifiable) return "not identifiable (" + e.reason + ")";
  return util::Format(format, scale * e.value) + " ± " + util::Format("%.2g", scale * e.std);
}

}  // namespace

std::string IdentifiedRobotParagraph(const SweptRobot& swept, const IdentifiedRobot& identified) {
  const identify::LoopIdentification& id = identified.id;
  const identify::ModelFit& f = id.fit;
  const sim::RobotOptions& r = swept.robot;
  std::ostringstream md;
  md << "**Identified back.** The simplest model's own run (gain " << util::Format("%g", swept.gain)
     << ", the same move, fast mode, no noise, " << util::Format("%g", swept.duration_s)
     << " s), given to `vergence identify-loop` as a recorded run would be (the "
     << identify::ToString(identified.model) << " model at the inner servo's "
     << util::Format("%g", r.servo_rate_hz) << " Hz, " << id.frames << " frames, period "
     << util::Format("%.4g", 1000 * id.period) << " ms): delay " << Value(f.delay, "%.1f", 1000)
     << " ms (swept " << util::Format("%.1f", 1000 * swept.latency_s) << " ms)";
  if (identified.model == identify::RobotModel::kSecondOrder) {
    md << ", natural frequency " << Value(f.natural_frequency, "%.3g", 1) << " Hz (swept "
       << util::Format("%g", r.natural_frequency_hz) << " Hz), damping "
       << Value(f.damping, "%.3g", 1) << " (swept " << util::Format("%g", r.damping) << ")";
  } else if (identified.model == identify::RobotModel::kFirstOrder) {
    md << ", time constant " << Value(f.time_constant, "%.1f", 1000) << " ms (swept "
       << util::Format("%.1f", 1000 * r.time_constant_s) << " ms)";
  }
  md << ", gain " << Value(f.gain, "%.4g", 1) << " (1 in the simulator)";
  if (identified.model != identify::RobotModel::kDelay) {
    md << "; the " << identify::ToString(identified.model) << " model is "
       << (id.richer_warranted ? "warranted" : "not warranted") << " (AIC "
       << util::Format("%.1f", f.aic) << " against the delay model's "
       << util::Format("%.1f", id.delay_fit.aic) << ")";
  }
  const stability::PlantResponse response = id.timing.robot.response;
  md << ". With the identified latency (" << util::Format("%.1f", 1000 * id.timing.Latency())
     << " ms) and "
     << (response == stability::PlantResponse::kNone
             ? std::string("no response of its own")
             : std::string(stability::ToString(response)) + " response")
     << " in the sampled model at exact calibration (docs/method.md, section 7): k_max = "
     << util::Format("%.3g", id.bounds.k_max)
     << " /s and k_osc = " << util::Format("%.3g", id.bounds.k_osc) << " /s";
  // Figure 6's gains against those limits.
  for (double k : {3.0, 4.0}) {
    md << (k == 3.0 ? ": gain " : ", gain ") << util::Format("%g", k) << " is "
       << (k < id.bounds.k_max ? "stable" : "unstable") << " and "
       << (k <= id.bounds.k_osc ? "free of oscillation" : "underdamped");
  }
  md << " in that model.\n\n";
  return md.str();
}

}  // namespace vergence::paper
