#include "vergence/identify/loop_json.h"

#include <cmath>

#include "vergence/identify/loop_timing.h"
#include "vergence/io/json_text.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"

namespace vergence::identify {

namespace {

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json EstimateJson(const Estimate& e) {
  nlohmann::json j = {
      {"value", Number(e.value)}, {"std", Number(e.std)}, {"identifiable", e.identifiable}};
  if (!e.identifiable) j["reason"] = e.reason;
  return j;
}

nlohmann::json FitJson(const ModelFit& f, double period) {
  nlohmann::json j = {{"model", ToString(f.model)},
                      {"delay",
                       {{"s", f.delay.value},
                        {"std_s", Number(f.delay.std)},
                        {"samples", f.delay.value / period},
                        {"std_samples", Number(f.delay.std / period)}}},
                      {"gain", EstimateJson(f.gain)},
                      {"residual_rms_m", f.residual_rms},
                      {"aic", f.aic},
                      {"parameters", f.parameter_count}};
  if (f.model == RobotModel::kFirstOrder) j["time_constant_s"] = EstimateJson(f.time_constant);
  if (f.model == RobotModel::kSecondOrder) {
    j["natural_frequency_hz"] = EstimateJson(f.natural_frequency);
    j["damping"] = EstimateJson(f.damping);
  }
  return j;
}

}  // namespace

nlohmann::json LoopJson(const LoopLog& log, const IdentifyOptions& options,
                        const LoopIdentification& id) {
  nlohmann::json j = {{"format", "vergence.loop/1"},
                      {"log", log.source},
                      {"layout", log.layout},
                      {"frames", id.frames},
                      {"measured_frames", id.measured_frames},
                      {"period_s", id.period},
                      {"period_from", id.period_given ? "given" : "median frame interval"},
                      {"period_spread", id.period_spread},
                      {"period_tolerance", options.period_tolerance},
                      {"servo_rate_hz", options.servo_rate},
                      {"model", ToString(id.fit.model)},
                      {"fit", FitJson(id.fit, id.period)}};
  if (id.fit.model != RobotModel::kDelay) j["delay_fit"] = FitJson(id.delay_fit, id.period);
  j["model_selection"] = {
      {"criterion", "AIC = n ln(RSS / n) + 2 k over the n = 3 x measured_frames residuals"},
      {"aic_delay", id.delay_fit.aic},
      {"aic_model", id.fit.aic},
      {"richer_warranted", id.richer_warranted}};
  j["gain_bounds"] = {{"M", "identity times the identified gain"},
                      {"model", ToString(id.richer_warranted ? id.fit.model : RobotModel::kDelay)},
                      {"period_s", id.timing.period},
                      {"latency_s", id.timing.Latency()},
                      {"delay_samples", id.timing.delay},
                      {"delay_fraction", id.timing.delay_fraction},
                      {"k_max", id.bounds.k_max},
                      {"k_max_unbounded", id.bounds.k_max_unbounded},
                      {"k_osc", id.bounds.k_osc},
                      {"robot_response_included", true},
                      {"sampled_robot", SampledRobotJson(id.timing.robot)}};
  return j;
}

namespace {

double Field(const nlohmann::json& obj, const std::string& key, const std::string& path,
             const std::string& source, bool required) {
  if (!obj.is_object() || !obj.contains(key) || obj[key].is_null()) {
    Require(!required, "expected a number", source, 0, path);
    return NAN;
  }
  Require(obj[key].is_number() && std::isfinite(obj[key].get<double>()), "expected a number",
          source, 0, path);
  return obj[key].get<double>();
}

// The model, delay, gain and response of one fit object (`key`: "fit" or "delay_fit").
void ParseFit(const nlohmann::json& j, const std::string& key, const std::string& source,
              IdentifiedLoop* out) {
  Require(j.contains(key) && j[key].is_object(), "expected an object", source, 0, key);
  const nlohmann::json& f = j[key];
  Require(f.contains("model") && f["model"].is_string(), "expected a string", source, 0,
          key + ".model");
  out->model =
      ForParameter("model", [&] { return ParseRobotModel(f["model"].get<std::string>()); });
  Require(f.contains("delay") && f["delay"].is_object(), "expected an object", source, 0,
          key + ".delay");
  out->delay = Field(f["delay"], "s", key + ".delay.s", source, true);
  Require(out->delay >= 0, "expected a delay >= 0 s", source, 0, key + ".delay.s");
  Require(f.contains("gain") && f["gain"].is_object(), "expected an object", source, 0,
          key + ".gain");
  out->gain = Field(f["gain"], "value", key + ".gain.value", source, true);
  Require(out->gain > 0, "expected a gain > 0", source, 0, key + ".gain.value");
  auto response = [&](const char* name, double lo) {
    if (!f.contains(name)) return double(NAN);
    const std::string path = key + "." + name + ".value";
    const double v = Field(f[name], "value", path, source, false);
    Require(std::isnan(v) || v > lo, "expected a value > " + std::to_string(lo), source, 0, path);
    return v;
  };
  out->time_constant = response("time_constant_s", 0);
  out->natural_frequency = response("natural_frequency_hz", 0);
  out->damping = response("damping", 0);
}

}  // namespace

IdentifiedLoop ParseLoopJson(const std::string& text, const std::string& source) {
  const nlohmann::json j = io::ParseJson(text, source);
  Require(j.is_object(), "expected a JSON object (vergence.loop/1)", source);
  Require(j.contains("format") && j["format"] == "vergence.loop/1",
          "expected \"format\": \"vergence.loop/1\"", source, 0, "format");
  IdentifiedLoop out;
  out.period = Field(j, "period_s", "period_s", source, true);
  Require(out.period > 0, "expected a period > 0 s", source, 0, "period_s");
  const double rate = Field(j, "servo_rate_hz", "servo_rate_hz", source, false);
  Require(std::isnan(rate) || rate >= 0, "expected a rate >= 0 Hz", source, 0, "servo_rate_hz");
  out.servo_rate = std::isnan(rate) ? 0 : rate;
  ParseFit(j, "fit", source, &out);
  if (out.model != RobotModel::kDelay) {
    // The richer fit stands only where it is warranted; the delay model's fit otherwise.
    const bool has = j.contains("model_selection") && j["model_selection"].is_object() &&
                     j["model_selection"].contains("richer_warranted");
    Require(has && j["model_selection"]["richer_warranted"].is_boolean(), "expected true or false",
            source, 0, "model_selection.richer_warranted");
    out.richer_warranted = j["model_selection"]["richer_warranted"].get<bool>();
    if (!out.richer_warranted) {
      IdentifiedLoop delay = out;
      ParseFit(j, "delay_fit", source, &delay);
      Require(delay.model == RobotModel::kDelay, "expected the delay model", source, 0,
              "delay_fit.model");
      out.model = RobotModel::kDelay;
      out.delay = delay.delay;
      out.gain = delay.gain;
    }
  }
  Require(out.model != RobotModel::kFirstOrder || std::isfinite(out.time_constant),
          "expected the identified time constant of the warranted first-order model", source, 0,
          "fit.time_constant_s.value");
  Require(out.model != RobotModel::kSecondOrder ||
              (std::isfinite(out.natural_frequency) && std::isfinite(out.damping)),
          "expected the identified frequency and damping of the warranted second-order model",
          source, 0, "fit.natural_frequency_hz.value");
  if (out.model != RobotModel::kFirstOrder) out.time_constant = NAN;
  if (out.model != RobotModel::kSecondOrder) out.natural_frequency = out.damping = NAN;
  return out;
}

IdentifiedLoop ReadLoopJson(const std::string& path) { return ParseLoopJson(ReadFile(path), path); }

}  // namespace vergence::identify
