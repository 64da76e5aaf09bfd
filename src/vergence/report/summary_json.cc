#include "vergence/report/summary_json.h"

namespace vergence::report {

nlohmann::json ServoJson(const sim::ServoSummary& r, const sim::ServoOptions& o) {
  nlohmann::json faults = nlohmann::json::array();
  for (const sim::FaultReport& f : r.faults) {
    faults.push_back({{"spec", f.fault.spec},
                      {"kind", sim::ToString(f.fault.kind)},
                      {"t", f.fault.t},
                      {"duration_s", f.fault.duration},
                      {"frames_affected", f.frames_affected},
                      {"max_error_m", f.max_error_m},
                      {"recovered", f.recovered},
                      {"recovery_time_s", JsonNumber(f.recovery_time_s)}});
  }
  return {
      {"format", "vergence.servo/1"},
      {"mode", o.mode == sim::Mode::kImages ? "images" : "fast"},
      {"converged", r.converged},
      {"diverged", r.diverged},
      {"oscillating", r.oscillating},
      {"final_position_error_m", r.final_position_error_m},
      {"final_image_error_px", JsonNumber(r.final_image_error_px)},
      {"settling_time_s", JsonNumber(r.settling_time_s)},
      {"overshoot_m", r.overshoot_m},
      {"reversals", r.reversals},
      {"max_speed_m_s", r.max_speed_m_s},
      {"track_losses", r.track_losses},
      {"legs_completed", r.legs_completed},
      {"lost_frames", r.lost_frames},
      {"station_keeping_rms_m",
       {JsonNumber(r.station_rms_m.x()), JsonNumber(r.station_rms_m.y()),
        JsonNumber(r.station_rms_m.z())}},
      {"faults", faults},
      {"frames", r.steps},
      {"rate_hz", o.rate_hz},
      {"latency_s", o.latency_s},
      {"jitter_s", o.jitter_s},
      {"gain", o.gain},
      {"integral_gain", o.integral_gain},
      {"observer_gain", o.observer ? nlohmann::json(o.observer_gain) : nullptr},
      {"projection", control::ToString(o.projection)},
      {"robot", o.robot.ideal ? "ideal" : "servo"},
      {"servo_rate_hz", o.robot.ideal ? nlohmann::json() : nlohmann::json(o.robot.servo_rate_hz)},
      {"robot_response",
       o.robot.ideal ? nlohmann::json() : nlohmann::json(ToString(o.robot.response))},
      {"robot_time_constant_s", o.robot.ideal || o.robot.response != sim::RobotResponse::kFirstOrder
                                    ? nlohmann::json()
                                    : nlohmann::json(o.robot.time_constant_s)},
      {"robot_feedforward", o.robot.ideal || o.robot.response != sim::RobotResponse::kFirstOrder
                                ? nlohmann::json()
                                : nlohmann::json(o.robot.feedforward)},
      {"robot_bandwidth_hz", o.robot.ideal || o.robot.response != sim::RobotResponse::kSecondOrder
                                 ? nlohmann::json()
                                 : nlohmann::json(o.robot.natural_frequency_hz)},
      {"robot_damping", o.robot.ideal || o.robot.response != sim::RobotResponse::kSecondOrder
                            ? nlohmann::json()
                            : nlohmann::json(o.robot.damping)},
      {"robot_integral_gain",
       o.robot.ideal ? nlohmann::json() : nlohmann::json(o.robot.integral_gain)},
      {"seed", o.seed}};
}

nlohmann::json ConfusionJson(const sim::Confusion& c) {
  nlohmann::json rows = nlohmann::json::object();
  const char* names[] = {"predicted_stable", "predicted_unstable"};
  for (int p = 0; p < 2; ++p) {
    nlohmann::json row = nlohmann::json::object();
    for (int o = 0; o < 4; ++o) row[sim::ToString(static_cast<sim::Observed>(o))] = c.counts[p][o];
    rows[names[p]] = row;
  }
  return {{"counts", rows},
          {"points", c.Total()},
          {"agreeing", c.Agreeing()},
          {"agreement", JsonNumber(c.Agreement())}};
}

nlohmann::json ValidationJson(const sim::ValidationResult& res, const sim::ValidateOptions& v,
                              const ValidationSettings& s) {
  nlohmann::json j = {{"format", "vergence.validate/1"},
                      {"points", res.points.size()},
                      {"runs", res.runs},
                      {"frames", res.steps},
                      {"out_of_view_points", res.out_of_view},
                      {"seconds", res.seconds},
                      {"period", s.sampled.period},
                      {"delay", s.sampled.delay},
                      {"delay_fraction", s.sampled.delay_fraction},
                      {"gain", s.sampled.gain},
                      {"integral_gain", s.sampled.integral_gain},
                      {"offset_m", v.offset_m},
                      {"duration_s", v.duration_s},
                      {"robot", s.robot},
                      {"continuous",
                       {{"away_from_boundary", ConfusionJson(res.continuous_away)},
                        {"all", ConfusionJson(res.continuous_all)}}},
                      {"sampled",
                       {{"away_from_boundary", ConfusionJson(res.sampled_away)},
                        {"all", ConfusionJson(res.sampled_all)}}},
                      {"inputs", s.inputs}};
  j["sampled_verdict"] = res.sampled_from_coefficients ? "coefficients" : "roots";
  if (res.sampled_from_coefficients) {
    j["sampled_root_disagreements"] = res.sampled_root_disagreements;
  }
  // The four agreements again at two levels, where batch expectations can reach them.
  for (const char* model : {"continuous", "sampled"}) {
    j["agreement"][std::string(model) + "_away"] = j[model]["away_from_boundary"]["agreement"];
    j["agreement"][std::string(model) + "_all"] = j[model]["all"]["agreement"];
  }
  return j;
}

namespace {

nlohmann::json Perturbation(const stability::PerturbationFamily& f, const std::vector<double>& p) {
  nlohmann::json j = nlohmann::json::array();
  for (int k = 0; k < f.Dim() && k < static_cast<int>(p.size()); ++k) {
    j.push_back({{"parameter", f.names[k]},
                 {"scaled", p[k]},
                 {"value", f.scales[k] * p[k]},
                 {"unit", f.units[k] == "factor" ? "relative focal change" : f.units[k]}});
  }
  return j;
}

}  // namespace

nlohmann::json MarginJson(bool planar, const stability::PerturbationFamily& family,
                          const stability::Region& region, const stability::MarginOptions& o) {
  const bool sampled = o.model == stability::MarginModel::kSampled;
  nlohmann::json j = {{"format", "vergence.margin/1"},
                      {"problem", planar ? "planar" : "rig"},
                      {"model", sampled ? "sampled" : "continuous"},
                      {"family",
                       {{"spec", family.spec},
                        {"parameters", family.names},
                        {"scales", family.scales},
                        {"units", family.units}}},
                      {"region", {{"spec", region.description}, {"points", region.points.size()}}},
                      {"algorithm", o.algorithm},
                      {"global_evaluations", o.global_evaluations},
                      {"local_evaluations", o.local_evaluations},
                      {"seed", o.seed}};
  if (sampled) {
    j["sampled"] = {{"period", o.sampled.period},
                    {"delay", o.sampled.delay},
                    {"delay_fraction", o.sampled.delay_fraction},
                    {"gain", o.sampled.gain},
                    {"integral_gain", o.sampled.integral_gain}};
  }
  return j;
}

void AddMarginResult(nlohmann::json* doc, const stability::PerturbationFamily& family,
                     const stability::MarginResult& r) {
  nlohmann::json& j = *doc;
  j["nominal_margin"] = r.nominal_margin;
  j["largest_radius"] = r.largest_radius;
  j["unbounded"] = r.unbounded;
  j["worst_radius"] = r.worst.radius;
  j["worst_perturbation"] = Perturbation(family, r.worst.p);
  j["worst_margin"] = r.worst.margin;
  j["worst_unstable_fraction"] = r.worst.unstable_fraction;
  j["evaluations"] = r.evaluations;
  j["bisection_steps"] = r.bisection_steps;
  j["seconds"] = r.seconds;
  j["message"] = r.message;
}

void AddWorstCase(nlohmann::json* doc, const stability::PerturbationFamily& family, double radius,
                  const stability::WorstCase& w, double seconds) {
  nlohmann::json& j = *doc;
  j["radius"] = radius;
  j["worst_perturbation"] = Perturbation(family, w.p);
  j["worst_margin"] = w.margin;
  j["unstable_fraction"] = w.unstable_fraction;
  j["evaluations"] = w.evaluations;
  j["seconds"] = seconds;
}

}  // namespace vergence::report
