#include "vergence/batch/manifest.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "vergence/io/json_text.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/suggest.h"

namespace vergence::batch {
namespace {

using nlohmann::json;

constexpr int kMaxRangeValues = 100000;

[[noreturn]] void Fail(const std::string& file, const std::string& path, const std::string& what) {
  throw InputError(Where(file, 0, path) + what);
}

std::string Key(const std::string& base, const std::string& key) {
  return base.empty() ? key : base + "." + key;
}
std::string Index(const std::string& base, size_t i) {
  return base + "[" + std::to_string(i) + "]";
}

std::string TypeName(const json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "a list";
  return "an object";
}

// Integral doubles become integers, so that 15 and 15.0 name the same run.
json Normalize(const json& v) {
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9007199254740992.0) {
      return json(static_cast<int64_t>(d));
    }
  }
  if (v.is_number_unsigned()) return json(static_cast<int64_t>(v.get<uint64_t>()));
  return v;
}

bool ValidVariable(const std::string& k) {
  if (k.size() < 2 || k[0] != '$') return false;
  if (!(std::isalpha(static_cast<unsigned char>(k[1])) || k[1] == '_')) return false;
  return std::all_of(k.begin() + 1, k.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

bool ValidOption(const std::string& k) {
  if (k.empty() || !std::isalnum(static_cast<unsigned char>(k[0]))) return false;
  return std::all_of(k.begin(), k.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
  });
}

// The names "${name}" refers to in a string.
std::vector<std::string> References(const std::string& s) {
  std::vector<std::string> out;
  for (size_t p = s.find("${"); p != std::string::npos; p = s.find("${", p + 2)) {
    const size_t e = s.find('}', p);
    if (e == std::string::npos) {
      out.push_back("");
      break;
    }
    out.push_back(s.substr(p + 2, e - p - 2));
  }
  return out;
}

// A scalar or a list of scalars, normalised; throws naming `path` otherwise.
json ParseValue(const json& v, const std::string& file, const std::string& path, bool in_list) {
  if (v.is_number() || v.is_string() || v.is_boolean()) return Normalize(v);
  if (v.is_array() && !in_list) {
    if (v.empty()) Fail(file, path, "an empty list is not a value");
    json out = json::array();
    for (size_t i = 0; i < v.size(); ++i) {
      if (!(v[i].is_number() || v[i].is_string())) {
        Fail(file, Index(path, i),
             "bad type: expected a number or string in a list value, got " + TypeName(v[i]));
      }
      out.push_back(Normalize(v[i]));
    }
    return out;
  }
  Fail(file, path,
       "bad type: expected a number, string, boolean or list of numbers/strings, got " +
           TypeName(v));
}

// Decimals in the shortest round-trip form of a double ("0.25" -> 2, "1e-05" -> 5).
int Decimals(double x) {
  std::string s = json(x).dump();
  int exp = 0;
  const size_t e = s.find_first_of("eE");
  if (e != std::string::npos) {
    exp = std::atoi(s.c_str() + e + 1);
    s = s.substr(0, e);
  }
  const size_t dot = s.find('.');
  const int frac = dot == std::string::npos ? 0 : static_cast<int>(s.size() - dot - 1);
  return std::max(0, frac - exp);
}

std::string DecimalString(int64_t scaled, int decimals) {
  std::string digits = std::to_string(scaled < 0 ? -scaled : scaled);
  if (decimals > 0) {
    if (static_cast<int>(digits.size()) <= decimals) {
      digits.insert(0, decimals + 1 - digits.size(), '0');
    }
    digits.insert(digits.size() - decimals, ".");
  }
  return (scaled < 0 ? "-" : "") + digits;
}

std::vector<json> ParseRange(const json& r, const std::string& file, const std::string& path) {
  for (const auto& [k, v] : r.items()) {
    if (k != "from" && k != "to" && k != "step") {
      Fail(file, Key(path, k),
           "unknown key in a range (expected from, to, step)" +
               util::DidYouMean(k, {"from", "to", "step"}));
    }
  }
  double x[3];
  const char* names[3] = {"from", "to", "step"};
  int decimals = 0;
  for (int i = 0; i < 3; ++i) {
    if (!r.contains(names[i])) Fail(file, path, std::string("a range needs '") + names[i] + "'");
    const json& v = r.at(names[i]);
    if (!v.is_number()) {
      Fail(file, Key(path, names[i]), "bad type: expected a number, got " + TypeName(v));
    }
    x[i] = v.get<double>();
    decimals = std::max(decimals, Decimals(x[i]));
  }
  if (decimals > 12) Fail(file, path, "a range needs at most 12 decimals");
  const double scale = std::pow(10.0, decimals);
  for (double v : x) {
    if (std::fabs(v * scale) > 1e15) Fail(file, path, "range values are too large");
  }
  const int64_t from = std::llround(x[0] * scale), to = std::llround(x[1] * scale),
                step = std::llround(x[2] * scale);
  if (step == 0) Fail(file, Key(path, "step"), "the step must not be 0");
  if ((to - from) != 0 && ((to - from) > 0) != (step > 0)) {
    Fail(file, path,
         "empty sweep: the step " + json(x[2]).dump() + " does not lead from " + json(x[0]).dump() +
             " to " + json(x[1]).dump());
  }
  const int64_t count = (to - from) / step + 1;
  if (count > kMaxRangeValues) {
    Fail(file, path,
         "the range has " + std::to_string(count) + " values (at most " +
             std::to_string(kMaxRangeValues) + ")");
  }
  std::vector<json> out;
  for (int64_t i = 0; i < count; ++i) {
    const std::string s = DecimalString(from + i * step, decimals);
    out.push_back(Normalize(json(std::strtod(s.c_str(), nullptr))));
  }
  return out;
}

std::vector<json> ParseSweepValues(const json& v, const std::string& file,
                                   const std::string& path) {
  if (v.is_object()) return ParseRange(v, file, path);
  if (!v.is_array()) {
    Fail(file, path,
         "bad type: expected a list of values or a range {from, to, step}, got " + TypeName(v));
  }
  if (v.empty()) Fail(file, path, "empty sweep (expected at least one value)");
  std::vector<json> out;
  for (size_t i = 0; i < v.size(); ++i)
    out.push_back(ParseValue(v[i], file, Index(path, i), false));
  return out;
}

void CheckKeys(const json& obj, const std::set<std::string>& allowed, const std::string& file,
               const std::string& path) {
  for (const auto& [k, v] : obj.items()) {
    if (!allowed.count(k)) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      Fail(file, Key(path, k),
           "unknown key (expected one of: " + list + ")" +
               util::DidYouMean(k, std::vector<std::string>(allowed.begin(), allowed.end())));
    }
  }
}

const json& RequireObject(const json& v, const std::string& file, const std::string& path) {
  if (!v.is_object()) Fail(file, path, "bad type: expected an object, got " + TypeName(v));
  return v;
}

std::string RequireString(const json& v, const std::string& file, const std::string& path) {
  if (!v.is_string()) Fail(file, path, "bad type: expected a string, got " + TypeName(v));
  return v.get<std::string>();
}

Condition ParseCondition(const json& v, const std::string& file, const std::string& path) {
  Condition c;
  c.text = v.is_string() ? v.get<std::string>() : v.dump();
  if (v.is_number() || v.is_boolean()) {
    c.op = "==";
    c.value = Normalize(v);
    return c;
  }
  if (!v.is_string()) {
    Fail(file, path,
         "bad type: expected a condition like \">= 0.999\", a number, a boolean or a string, got " +
             TypeName(v));
  }
  const std::string s = v.get<std::string>();
  static const char* kOps[] = {">=", "<=", "==", "!=", ">", "<"};
  for (const char* op : kOps) {
    if (s.rfind(op, 0) == 0) {
      std::string rest = s.substr(std::string(op).size());
      rest.erase(0, rest.find_first_not_of(" \t"));
      rest.erase(rest.find_last_not_of(" \t") + 1);
      c.op = op;
      if (rest == "true" || rest == "false") {
        if (c.op != "==" && c.op != "!=") Fail(file, path, "booleans compare with == or != only");
        c.value = rest == "true";
        return c;
      }
      char* end = nullptr;
      const double d = std::strtod(rest.c_str(), &end);
      if (rest.empty() || end != rest.c_str() + rest.size() || !std::isfinite(d)) {
        Fail(file, path, "expected a finite number after '" + c.op + "', got '" + rest + "'");
      }
      c.value = Normalize(json(d));
      return c;
    }
  }
  c.op = "==";
  c.value = s;
  return c;
}

struct Axis {
  std::vector<std::string> keys;
  std::vector<std::vector<json>> points;  // points[i][k]: value of keys[k] at point i
};

std::string Substitute(const std::string& s, const json& params) {
  std::string out;
  size_t pos = 0;
  for (size_t p = s.find("${", pos); p != std::string::npos; p = s.find("${", pos)) {
    const size_t e = s.find('}', p);
    const std::string name = s.substr(p + 2, e - p - 2);
    out += s.substr(pos, p - pos);
    if (name == "run_dir") {
      out += s.substr(p, e - p + 1);  // resolved when the command line is built
    } else {
      out += FormatValue(params.at("$" + name));
    }
    pos = e + 1;
  }
  return out + s.substr(pos);
}

json SubstituteAll(const json& v, const json& params) {
  if (v.is_string()) return Substitute(v.get<std::string>(), params);
  if (v.is_array()) {
    json out = json::array();
    for (const json& e : v) out.push_back(SubstituteAll(e, params));
    return out;
  }
  return v;
}

struct ExperimentContext {
  const std::string& file;
  const std::string path;  // "experiments[i]"
  const CommandSpec& spec;
  const std::set<std::string> managed;  // the options the batch sets itself
  const int64_t max_runs;               // ManifestOptions::max_runs, for the whole manifest
  const int64_t runs_before;            // of the experiments before this one
};

// Checks one parameter name and value for this experiment's command.
void CheckParam(const ExperimentContext& ctx, const std::string& name, const json& value,
                const std::string& path) {
  if (name.empty()) Fail(ctx.file, path, "empty parameter name");
  if (name[0] == '$') {
    if (!ValidVariable(name)) {
      Fail(ctx.file, path, "bad variable name (expected $ then letters, digits, _)");
    }
    if (name == "$run_dir") Fail(ctx.file, path, "$run_dir is reserved (the run's folder)");
    return;
  }
  if (!ValidOption(name)) {
    Fail(ctx.file, path,
         "bad parameter name (expected an option name without dashes, e.g. \"alpha\" for "
         "the option alpha)");
  }
  if (ctx.managed.count(name)) {
    Fail(ctx.file, path,
         "--" + name +
             " is set by the batch (it writes into the run folder; ask for extra "
             "outputs with \"outputs\")");
  }
  if (ctx.spec.options) {
    const auto it = ctx.spec.options->takes_value.find(name);
    if (it == ctx.spec.options->takes_value.end()) {
      std::vector<std::string> options;
      for (const auto& [option, takes_value] : ctx.spec.options->takes_value) {
        options.push_back(option);
      }
      Fail(ctx.file, path,
           "unknown parameter: '" + ctx.spec.name + "' has no option --" + name +
               util::DidYouMean(name, options));
    }
    if (!it->second && !value.is_boolean()) {
      Fail(ctx.file, path,
           "--" + name + " is a flag: expected true or false, got " + TypeName(value));
    }
    if (it->second && value.is_boolean()) {
      Fail(ctx.file, path, "--" + name + " takes a value, not a boolean");
    }
  }
}

void CheckReferences(const json& v, const std::set<std::string>& vars, const std::string& file,
                     const std::string& path) {
  if (v.is_array()) {
    for (size_t i = 0; i < v.size(); ++i) CheckReferences(v[i], vars, file, Index(path, i));
    return;
  }
  if (!v.is_string()) return;
  for (const std::string& r : References(v.get<std::string>())) {
    if (r.empty()) Fail(file, path, "unterminated '${' in '" + v.get<std::string>() + "'");
    if (r != "run_dir" && !vars.count("$" + r)) {
      Fail(file, path,
           "'${" + r + "}' names no variable (define \"$" + r +
               "\" in params, defaults, sweep or zip)");
    }
  }
}

// An experiment's parameters as they are parsed: fixed values, then the swept axes.
struct ParamSpace {
  json fixed = json::object();
  std::map<std::string, std::string> origin;  // fixed parameter -> JSON path that set it
  std::set<std::string> own;                  // set in the experiment's "params"
  std::vector<Axis> axes;                     // one per sweep key, zip group, replicates
  std::set<std::string> swept;
  std::string seed_param;  // the option derived per run; "" without "seeds"

  bool Sets(const std::string& k) const { return fixed.contains(k) || swept.count(k); }
};

// The experiment's name (a folder name, unique in the manifest).
std::string ParseName(const json& e, const std::string& file, const std::string& path,
                      std::set<std::string>* names) {
  if (!e.contains("name")) Fail(file, path, "missing key 'name'");
  const std::string name = RequireString(e["name"], file, Key(path, "name"));
  if (name.empty() || name[0] == '.' || !std::all_of(name.begin(), name.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
      })) {
    Fail(file, Key(path, "name"),
         "bad experiment name '" + name + "' (letters, digits, '-', '_', '.'; used as a folder)");
  }
  if (!names->insert(name).second) {
    Fail(file, Key(path, "name"), "two experiments are named '" + name + "'");
  }
  return name;
}

// The registered command the experiment names.
std::shared_ptr<const CommandSpec> ParseCommand(const json& e, const std::string& file,
                                                const std::string& path,
                                                const CommandRegistry& commands) {
  if (!e.contains("command")) Fail(file, path, "missing key 'command'");
  const std::string name = RequireString(e["command"], file, Key(path, "command"));
  std::shared_ptr<const CommandSpec> spec = commands.Find(name);
  if (!spec) {
    std::string list;
    for (const std::string& k : commands.Names()) list += (list.empty() ? "" : ", ") + k;
    Fail(file, Key(path, "command"),
         "unknown command '" + name + "' (known: " + list + ")" +
             util::DidYouMean(name, commands.Names()));
  }
  return spec;
}

// Fixed parameters: the manifest's defaults, then the experiment's own "params".
void AddFixedParams(const ExperimentContext& ctx, const json& e, const json& defaults,
                    ParamSpace* ps) {
  for (const auto& [k, v] : defaults.items()) {
    CheckParam(ctx, k, v, Key("defaults", k));
    ps->fixed[k] = ParseValue(v, ctx.file, Key("defaults", k), false);
    ps->origin[k] = Key("defaults", k);
  }
  if (!e.contains("params")) return;
  const std::string pp = Key(ctx.path, "params");
  for (const auto& [k, v] : RequireObject(e["params"], ctx.file, pp).items()) {
    CheckParam(ctx, k, v, Key(pp, k));
    ps->fixed[k] = ParseValue(v, ctx.file, Key(pp, k), false);
    ps->origin[k] = Key(pp, k);
    ps->own.insert(k);
  }
}

// Marks `k` (at JSON path `kp`) swept; it may be neither set in "params" nor swept twice.
void AddSwept(const ExperimentContext& ctx, const std::string& k, const std::string& kp,
              ParamSpace* ps) {
  if (ps->own.count(k)) Fail(ctx.file, kp, "'" + k + "' is also set in " + ps->origin[k]);
  if (!ps->swept.insert(k).second) Fail(ctx.file, kp, "'" + k + "' is swept twice");
}

// The values of a swept parameter, each checked against the command's options.
std::vector<json> ParseSweptValues(const ExperimentContext& ctx, const std::string& k,
                                   const json& v, const std::string& kp) {
  std::vector<json> vals = ParseSweepValues(v, ctx.file, kp);
  for (const json& val : vals) CheckParam(ctx, k, val, kp);
  return vals;
}

// "sweep": one axis per key, in sorted key order.
void AddSweepAxes(const ExperimentContext& ctx, const json& e, ParamSpace* ps) {
  if (!e.contains("sweep")) return;
  const std::string sp = Key(ctx.path, "sweep");
  const json& sw = RequireObject(e["sweep"], ctx.file, sp);
  if (sw.empty()) Fail(ctx.file, sp, "empty sweep (expected at least one parameter)");
  for (const auto& [k, v] : sw.items()) {
    const std::string kp = Key(sp, k);
    AddSwept(ctx, k, kp, ps);
    Axis a;
    a.keys = {k};
    for (json& val : ParseSweptValues(ctx, k, v, kp)) a.points.push_back({std::move(val)});
    ps->axes.push_back(std::move(a));
  }
}

// One zip group (at JSON path `gp`): its lists advance together, so they have one length.
Axis ParseZipGroup(const ExperimentContext& ctx, const json& group, const std::string& gp,
                   ParamSpace* ps) {
  RequireObject(group, ctx.file, gp);
  if (group.empty()) Fail(ctx.file, gp, "empty zip (expected at least one parameter)");
  Axis a;
  std::string lengths;
  std::vector<std::vector<json>> columns;
  for (const auto& [k, v] : group.items()) {
    const std::string kp = Key(gp, k);
    AddSwept(ctx, k, kp, ps);
    std::vector<json> vals = ParseSweptValues(ctx, k, v, kp);
    lengths += (lengths.empty() ? "" : ", ") + k + ": " + std::to_string(vals.size());
    a.keys.push_back(k);
    columns.push_back(std::move(vals));
  }
  const size_t n = columns.front().size();
  for (const auto& c : columns) {
    if (c.size() != n) {
      Fail(ctx.file, gp, "zipped lists have different lengths (" + lengths + ")");
    }
  }
  for (size_t i = 0; i < n; ++i) {
    std::vector<json> point;
    for (auto& c : columns) point.push_back(c[i]);
    a.points.push_back(std::move(point));
  }
  return a;
}

// "zip": one group (an object) or a list of groups, one axis each.
void AddZipAxes(const ExperimentContext& ctx, const json& e, ParamSpace* ps) {
  if (!e.contains("zip")) return;
  const std::string zp = Key(ctx.path, "zip");
  const json& z = e["zip"];
  if (!z.is_array()) {
    ps->axes.push_back(ParseZipGroup(ctx, z, zp, ps));
    return;
  }
  if (z.empty()) Fail(ctx.file, zp, "empty zip (expected at least one group)");
  for (size_t g = 0; g < z.size(); ++g)
    ps->axes.push_back(ParseZipGroup(ctx, z[g], Index(zp, g), ps));
}

// "seeds": a command option derived per run, and replicates (an axis of "$replicate").
void AddSeeds(const ExperimentContext& ctx, const json& e, ParamSpace* ps) {
  if (!e.contains("seeds")) return;
  const std::string& file = ctx.file;
  const std::string sp = Key(ctx.path, "seeds");
  const json& s = RequireObject(e["seeds"], file, sp);
  CheckKeys(s, {"param", "replicates"}, file, sp);
  std::string seed_param = ctx.spec.seed_option;
  if (s.contains("param")) {
    seed_param = RequireString(s["param"], file, Key(sp, "param"));
  } else if (seed_param.empty()) {
    Fail(file, sp, "'" + ctx.spec.name + "' has no seed option; name one with \"param\"");
  }
  CheckParam(ctx, seed_param, json(1), Key(sp, "param"));
  if (seed_param[0] == '$') Fail(file, Key(sp, "param"), "the seed must be a command option");
  if (ps->Sets(seed_param)) {
    Fail(file, Key(sp, "param"), "'" + seed_param + "' is derived here and set elsewhere too");
  }
  int replicates = 1;
  if (s.contains("replicates")) {
    const json& r = s["replicates"];
    if (!r.is_number_integer() || r.get<int64_t>() < 1 || r.get<int64_t>() > 10000) {
      Fail(file, Key(sp, "replicates"), "expected an integer from 1 to 10000");
    }
    replicates = r.get<int>();
  }
  if (replicates > 1) {
    if (ps->Sets("$replicate")) {
      Fail(file, Key(sp, "replicates"), "$replicate is set by replicates and elsewhere too");
    }
    Axis a;
    a.keys = {"$replicate"};
    for (int r = 0; r < replicates; ++r) a.points.push_back({json(r)});
    ps->axes.push_back(std::move(a));
    ps->swept.insert("$replicate");
  }
  ps->swept.insert(seed_param);
  ps->seed_param = seed_param;
}

// Every "${name}" must name a variable that is set (fixed or swept).
void CheckVariableReferences(const ExperimentContext& ctx, const ParamSpace& ps) {
  std::set<std::string> vars;
  for (const auto& [k, v] : ps.fixed.items()) {
    if (k[0] == '$') vars.insert(k);
  }
  for (const std::string& k : ps.swept) {
    if (k[0] == '$') vars.insert(k);
  }
  for (const auto& [k, v] : ps.fixed.items()) {
    CheckReferences(v, vars, ctx.file, ps.origin.at(k));
  }
  for (const Axis& a : ps.axes) {
    for (const auto& point : a.points) {
      for (size_t k = 0; k < a.keys.size(); ++k) {
        CheckReferences(point[k], vars, ctx.file, Key(ctx.path, "sweep") + "." + a.keys[k]);
      }
    }
  }
}

// The command's required options must be set (the batch's own outputs aside).
void CheckRequiredOptions(const ExperimentContext& ctx, const ParamSpace& ps) {
  if (!ctx.spec.options) return;
  for (const std::string& r : ctx.spec.options->required) {
    if (ctx.managed.count(r)) continue;
    if (!ps.Sets(r) && r != ps.seed_param) {
      Fail(ctx.file, ctx.path,
           "missing parameter '" + r + "' (--" + r + " is required by '" + ctx.spec.name + "')");
    }
  }
}

// "outputs": extra files the command writes, by option name; sorted, once each.
std::vector<std::string> ParseOutputs(const ExperimentContext& ctx, const json& e,
                                      const CommandRegistry& commands) {
  std::vector<std::string> outputs;
  if (!e.contains("outputs")) return outputs;
  const std::string op = Key(ctx.path, "outputs");
  const json& list = e["outputs"];
  const std::vector<std::string> known = commands.OutputNames();
  std::string names, quoted;  // "a, b" and "\"a\", \"b\""
  for (const std::string& k : known) {
    names += (names.empty() ? "" : ", ") + k;
    quoted += (quoted.empty() ? "\"" : ", \"") + k + "\"";
  }
  if (!list.is_array()) {
    Fail(ctx.file, op, "bad type: expected a list like [" + quoted + "], got " + TypeName(list));
  }
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string o = RequireString(list[i], ctx.file, Index(op, i));
    if (std::find(known.begin(), known.end(), o) == known.end()) {
      Fail(ctx.file, Index(op, i),
           "unknown output '" + o + "' (" + names + ")" + util::DidYouMean(o, known));
    }
    if (!ctx.spec.FindOutput(o)) {
      Fail(ctx.file, Index(op, i), "'" + ctx.spec.name + "' writes no " + o);
    }
    outputs.push_back(o);
  }
  std::sort(outputs.begin(), outputs.end());
  outputs.erase(std::unique(outputs.begin(), outputs.end()), outputs.end());
  return outputs;
}

// KEY ("timeout", "expected_seconds"): seconds > 0; 0 when absent.
double ParseSeconds(const json& e, const char* key, const std::string& file,
                    const std::string& path) {
  if (!e.contains(key)) return 0;
  const json& t = e[key];
  if (!t.is_number() || !(t.get<double>() > 0) || !std::isfinite(t.get<double>())) {
    Fail(file, Key(path, key), "expected a number of seconds > 0");
  }
  return t.get<double>();
}

// "expect": {METRIC: CONDITION | [CONDITION, ...]}.
std::vector<Expectation> ParseExpectations(const json& e, const std::string& file,
                                           const std::string& path) {
  std::vector<Expectation> out;
  if (!e.contains("expect")) return out;
  const std::string xp = Key(path, "expect");
  for (const auto& [k, v] : RequireObject(e["expect"], file, xp).items()) {
    Expectation x;
    x.metric = k;
    if (k.empty()) Fail(file, xp, "empty metric name");
    if (v.is_array()) {
      if (v.empty()) Fail(file, Key(xp, k), "empty list of conditions");
      for (size_t i = 0; i < v.size(); ++i) {
        x.conditions.push_back(ParseCondition(v[i], file, Index(Key(xp, k), i)));
      }
    } else {
      x.conditions.push_back(ParseCondition(v, file, Key(xp, k)));
    }
    out.push_back(std::move(x));
  }
  return out;
}

// "plots": metric names.
std::vector<std::string> ParsePlots(const json& e, const std::string& file,
                                    const std::string& path) {
  std::vector<std::string> out;
  if (!e.contains("plots")) return out;
  const std::string pp = Key(path, "plots");
  if (!e["plots"].is_array()) Fail(file, pp, "bad type: expected a list of metric names");
  for (size_t i = 0; i < e["plots"].size(); ++i) {
    out.push_back(RequireString(e["plots"][i], file, Index(pp, i)));
  }
  return out;
}

// The parameters of one run: the fixed values with one point of every axis, "${var}"
// substituted, and the derived seed (a hash of everything else about the run).
json ResolveParams(const ParamSpace& ps, const std::vector<size_t>& at, const std::string& command,
                   int64_t base_seed) {
  json params = ps.fixed;
  for (size_t a = 0; a < ps.axes.size(); ++a) {
    for (size_t k = 0; k < ps.axes[a].keys.size(); ++k) {
      params[ps.axes[a].keys[k]] = ps.axes[a].points[at[a]][k];
    }
  }
  json resolved = json::object();
  for (const auto& [k, v] : params.items()) resolved[k] = SubstituteAll(v, params);
  if (!ps.seed_param.empty()) {
    const json basis = {{"base", base_seed},
                        {"command", command},
                        {"params", resolved},
                        {"replicate", resolved.value("$replicate", json(0))}};
    resolved[ps.seed_param] = static_cast<int64_t>(Fnv1a64(basis.dump()) & 0x7fffffffULL);
  }
  return resolved;
}

// The cartesian product over the axes, the first axis slowest, into `ex->runs`; two runs
// with the same parameters are an error.
void ExpandRuns(const ExperimentContext& ctx, const ParamSpace& ps, size_t ei, int64_t base_seed,
                const std::shared_ptr<const CommandSpec>& spec,
                const std::vector<std::string>& outputs, double timeout, double expected_seconds,
                Experiment* ex) {
  int64_t total = 1;
  std::string product;
  for (const Axis& a : ps.axes) {
    const int64_t n = static_cast<int64_t>(a.points.size());
    product += (product.empty() ? "" : " x ") + std::to_string(n);
    // Checked before multiplying on: the product of a few large axes overflows int64.
    if (n > 0 && total > (ctx.max_runs - ctx.runs_before) / n) {
      Fail(ctx.file, ctx.path,
           "the manifest expands to more than " + std::to_string(ctx.max_runs) +
               " runs (this experiment: " + product + (&a == &ps.axes.back() ? "" : " x ...") +
               " values" +
               (ctx.runs_before > 0
                    ? ", after " + std::to_string(ctx.runs_before) + " in the experiments before it"
                    : "") +
               "); raise the limit with " + Param("max_runs") + " N if that is meant");
    }
    total *= n;
  }
  std::vector<size_t> at(ps.axes.size(), 0);
  std::map<std::string, int> ids;
  for (int64_t n = 0; n < total; ++n) {
    Run run;
    run.experiment = ex->name;
    run.experiment_index = static_cast<int>(ei);
    run.index = static_cast<int>(n);
    run.command = spec->name;
    run.spec = spec;
    run.params = ResolveParams(ps, at, spec->name, base_seed);
    run.outputs = outputs;
    run.timeout = timeout;
    run.expected_seconds = expected_seconds;
    run.id = HexId(Fnv1a64(run.Canonical().dump()));
    const auto [it, fresh] = ids.emplace(run.id, static_cast<int>(n));
    if (!fresh) {
      Fail(ctx.file, ctx.path,
           "runs " + std::to_string(it->second) + " and " + std::to_string(n) +
               " resolve to the same parameters " + run.params.dump());
    }
    ex->runs.push_back(std::move(run));
    for (size_t a = ps.axes.size(); a-- > 0;) {
      if (++at[a] < ps.axes[a].points.size()) break;
      at[a] = 0;
    }
  }
}

// One experiment, checked in the order its keys are documented, then expanded into runs.
Experiment ParseExperiment(const json& e, size_t ei, const json& defaults, int64_t base_seed,
                           const std::string& file, const CommandRegistry& commands,
                           int64_t max_runs, int64_t runs_before, std::set<std::string>* names) {
  const std::string path = Index("experiments", ei);
  RequireObject(e, file, path);
  CheckKeys(e,
            {"name", "command", "description", "params", "sweep", "zip", "seeds", "outputs",
             "expect", "plots", "timeout", "expected_seconds"},
            file, path);
  Experiment ex;
  ex.name = ParseName(e, file, path, names);
  const std::shared_ptr<const CommandSpec> spec = ParseCommand(e, file, path, commands);
  ex.command = spec->name;
  const ExperimentContext ctx{file, path, *spec, spec->ManagedOptions(), max_runs, runs_before};
  if (e.contains("description")) {
    ex.description = RequireString(e["description"], file, Key(path, "description"));
  }

  ParamSpace ps;
  AddFixedParams(ctx, e, defaults, &ps);
  AddSweepAxes(ctx, e, &ps);
  AddZipAxes(ctx, e, &ps);
  AddSeeds(ctx, e, &ps);
  CheckVariableReferences(ctx, ps);
  CheckRequiredOptions(ctx, ps);
  const std::vector<std::string> outputs = ParseOutputs(ctx, e, commands);
  const double timeout = ParseSeconds(e, "timeout", file, path);
  const double expected_seconds = ParseSeconds(e, "expected_seconds", file, path);
  ex.expect = ParseExpectations(e, file, path);
  ex.plots = ParsePlots(e, file, path);
  ex.swept.assign(ps.swept.begin(), ps.swept.end());
  ExpandRuns(ctx, ps, ei, base_seed, spec, outputs, timeout, expected_seconds, &ex);
  return ex;
}

}  // namespace

void ManifestOptions::Check() const {
  Require(max_runs >= 1, Param("max_runs") + ": must be >= 1, got " + std::to_string(max_runs));
}

const CommandRegistry& ManifestOptions::Commands() const {
  return commands ? *commands : ProcessCommands();
}

nlohmann::json Run::Canonical() const {
  return {{"command", command}, {"params", params}, {"outputs", outputs}};
}

std::vector<const Run*> Manifest::AllRuns() const {
  std::vector<const Run*> out;
  for (const Experiment& e : experiments) {
    const size_t first = out.size();
    for (const Run& r : e.runs) out.push_back(&r);
    std::sort(out.begin() + first, out.end(),
              [](const Run* a, const Run* b) { return a->id < b->id; });
  }
  return out;
}

uint64_t Fnv1a64(const std::string& bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string HexId(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string FormatValue(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array()) {
    std::string s;
    for (const auto& e : v) s += (s.empty() ? "" : ",") + FormatValue(e);
    return s;
  }
  return v.dump();
}

std::vector<std::string> BuildArgs(const Run& run, const std::string& run_dir) {
  if (!run.spec) throw std::logic_error("batch: run '" + run.id + "' has no registered command");
  const CommandSpec& spec = *run.spec;
  std::vector<std::string> args = spec.words;
  for (const auto& [k, v] : run.params.items()) {
    if (k[0] == '$') continue;
    const std::string flag = "--" + k;
    if (v.is_boolean()) {
      if (v.get<bool>()) args.push_back(flag);
      continue;
    }
    std::string value = FormatValue(v);
    for (size_t p = value.find("${run_dir}"); p != std::string::npos;
         p = value.find("${run_dir}", p + run_dir.size())) {
      value.replace(p, 10, run_dir);
    }
    args.push_back(flag + "=" + value);
  }
  const std::filesystem::path dir(run_dir);
  auto point_into_run_dir = [&](const OutputOption& o) {
    args.push_back("--" + o.option + "=" + (dir / o.file).string());
  };
  if (spec.summary) point_into_run_dir(*spec.summary);
  for (const std::string& o : run.outputs) {
    const OutputOption* out = spec.FindOutput(o);
    if (!out) throw std::logic_error("batch: '" + spec.name + "' writes no " + o);
    point_into_run_dir(*out);
  }
  if (spec.result) point_into_run_dir(*spec.result);
  return args;
}

Manifest ParseManifest(const std::string& text, const std::string& file,
                       const ManifestOptions& options) {
  options.Check();
  const json j = io::ParseJson(text, file);
  RequireObject(j, file, "");
  CheckKeys(j, {"format", "title", "description", "seed", "defaults", "experiments"}, file, "");
  Manifest m;
  m.file = file;
  m.json = j;
  if (j.contains("format")) {
    const std::string f = RequireString(j["format"], file, "format");
    if (f != "vergence.batch/1")
      Fail(file, "format", "expected \"vergence.batch/1\", got \"" + f + "\"");
  }
  if (j.contains("title")) m.title = RequireString(j["title"], file, "title");
  if (j.contains("description")) RequireString(j["description"], file, "description");
  int64_t seed = 0;
  if (j.contains("seed")) {
    if (!j["seed"].is_number_integer()) Fail(file, "seed", "bad type: expected an integer");
    seed = j["seed"].get<int64_t>();
  }
  json defaults = json::object();
  if (j.contains("defaults")) defaults = RequireObject(j["defaults"], file, "defaults");
  if (!j.contains("experiments")) Fail(file, "", "missing key 'experiments'");
  const json& ex = j["experiments"];
  if (!ex.is_array()) Fail(file, "experiments", "bad type: expected a list, got " + TypeName(ex));
  if (ex.empty()) Fail(file, "experiments", "no experiments");
  std::set<std::string> names;
  int64_t runs = 0;
  for (size_t i = 0; i < ex.size(); ++i) {
    m.experiments.push_back(ParseExperiment(ex[i], i, defaults, seed, file, options.Commands(),
                                            options.max_runs, runs, &names));
    runs += static_cast<int64_t>(m.experiments.back().runs.size());
  }
  return m;
}

Manifest ReadManifest(const std::string& path, const ManifestOptions& options) {
  return ParseManifest(ReadFile(path), path, options);
}

}  // namespace vergence::batch
