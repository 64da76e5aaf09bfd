#include "vergence/batch/manifest.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"

namespace vergence::batch {
namespace {

using nlohmann::json;

constexpr int kMaxRangeValues = 100000;
constexpr int64_t kMaxRuns = 1000000;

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
      Fail(file, Key(path, k), "unknown key in a range (expected from, to, step)");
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
      Fail(file, Key(path, k), "unknown key (expected one of: " + list + ")");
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

// The option names the batch writes itself for this command.
std::set<std::string> ManagedOptions(const CommandKind& kind) {
  std::set<std::string> s;
  if (!kind.summary_flag.empty()) s.insert(kind.summary_flag.substr(2));
  if (kind.png) s.insert("png");
  if (kind.csv) s.insert("csv");
  if (!kind.output_flag.empty()) {
    s.insert(kind.output_flag.substr(2));
    s.insert("o");
  }
  return s;
}

struct ExperimentContext {
  const std::string& file;
  const CommandKind& kind;
  const CommandOptions* options;  // nullptr: unchecked
  std::set<std::string> managed;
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
         "--alpha)");
  }
  if (ctx.managed.count(name)) {
    Fail(ctx.file, path,
         "--" + name +
             " is set by the batch (it writes into the run folder; ask for extra "
             "outputs with \"outputs\")");
  }
  if (ctx.options) {
    const auto it = ctx.options->takes_value.find(name);
    if (it == ctx.options->takes_value.end()) {
      Fail(ctx.file, path, "unknown parameter: '" + ctx.kind.name + "' has no option --" + name);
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

Experiment ParseExperiment(const json& e, size_t ei, const json& defaults, int64_t base_seed,
                           const std::string& file, const ManifestOptions& options,
                           std::set<std::string>* names) {
  const std::string path = Index("experiments", ei);
  RequireObject(e, file, path);
  CheckKeys(e,
            {"name", "command", "description", "params", "sweep", "zip", "seeds", "outputs",
             "expect", "plots", "timeout"},
            file, path);
  Experiment ex;
  if (!e.contains("name")) Fail(file, path, "missing key 'name'");
  ex.name = RequireString(e["name"], file, Key(path, "name"));
  if (ex.name.empty() || ex.name[0] == '.' ||
      !std::all_of(ex.name.begin(), ex.name.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
      })) {
    Fail(
        file, Key(path, "name"),
        "bad experiment name '" + ex.name + "' (letters, digits, '-', '_', '.'; used as a folder)");
  }
  if (!names->insert(ex.name).second) {
    Fail(file, Key(path, "name"), "two experiments are named '" + ex.name + "'");
  }
  if (!e.contains("command")) Fail(file, path, "missing key 'command'");
  ex.command = RequireString(e["command"], file, Key(path, "command"));
  const CommandKind* kind = FindCommandKind(ex.command);
  if (!kind) {
    std::string list;
    for (const CommandKind& k : CommandKinds()) list += (list.empty() ? "" : ", ") + k.name;
    Fail(file, Key(path, "command"), "unknown command '" + ex.command + "' (known: " + list + ")");
  }
  const CommandOptions* opts = nullptr;
  if (!options.catalog.empty()) {
    const auto it = options.catalog.find(kind->name);
    if (it != options.catalog.end()) opts = &it->second;
  }
  const ExperimentContext ctx{file, *kind, opts, ManagedOptions(*kind)};
  if (e.contains("description")) {
    ex.description = RequireString(e["description"], file, Key(path, "description"));
  }

  // Fixed parameters: defaults, then the experiment's own.
  json fixed = json::object();
  std::map<std::string, std::string> origin;  // parameter -> JSON path that set it
  for (const auto& [k, v] : defaults.items()) {
    CheckParam(ctx, k, v, Key("defaults", k));
    fixed[k] = ParseValue(v, file, Key("defaults", k), false);
    origin[k] = Key("defaults", k);
  }
  std::set<std::string> own;
  if (e.contains("params")) {
    const std::string pp = Key(path, "params");
    for (const auto& [k, v] : RequireObject(e["params"], file, pp).items()) {
      CheckParam(ctx, k, v, Key(pp, k));
      fixed[k] = ParseValue(v, file, Key(pp, k), false);
      origin[k] = Key(pp, k);
      own.insert(k);
    }
  }

  // Swept axes: one per sweep key (sorted), one per zip group.
  std::vector<Axis> axes;
  std::set<std::string> swept;
  auto add_swept = [&](const std::string& k, const std::string& kp) {
    if (own.count(k)) Fail(file, kp, "'" + k + "' is also set in " + origin[k]);
    if (!swept.insert(k).second) Fail(file, kp, "'" + k + "' is swept twice");
  };
  if (e.contains("sweep")) {
    const std::string sp = Key(path, "sweep");
    const json& sw = RequireObject(e["sweep"], file, sp);
    if (sw.empty()) Fail(file, sp, "empty sweep (expected at least one parameter)");
    for (const auto& [k, v] : sw.items()) {
      const std::string kp = Key(sp, k);
      add_swept(k, kp);
      Axis a;
      a.keys = {k};
      for (json& val : ParseSweepValues(v, file, kp)) {
        CheckParam(ctx, k, val, kp);
        a.points.push_back({std::move(val)});
      }
      axes.push_back(std::move(a));
    }
  }
  if (e.contains("zip")) {
    const std::string zp = Key(path, "zip");
    std::vector<std::pair<json, std::string>> groups;
    if (e["zip"].is_array()) {
      if (e["zip"].empty()) Fail(file, zp, "empty zip (expected at least one group)");
      for (size_t g = 0; g < e["zip"].size(); ++g) groups.emplace_back(e["zip"][g], Index(zp, g));
    } else {
      groups.emplace_back(e["zip"], zp);
    }
    for (const auto& [group, gp] : groups) {
      RequireObject(group, file, gp);
      if (group.empty()) Fail(file, gp, "empty zip (expected at least one parameter)");
      Axis a;
      std::string lengths;
      size_t n = 0;
      bool first = true, mismatch = false;
      std::vector<std::vector<json>> columns;
      for (const auto& [k, v] : group.items()) {
        const std::string kp = Key(gp, k);
        add_swept(k, kp);
        std::vector<json> vals = ParseSweepValues(v, file, kp);
        for (const json& val : vals) CheckParam(ctx, k, val, kp);
        lengths += (lengths.empty() ? "" : ", ") + k + ": " + std::to_string(vals.size());
        if (first) n = vals.size();
        mismatch |= vals.size() != n;
        first = false;
        a.keys.push_back(k);
        columns.push_back(std::move(vals));
      }
      if (mismatch) Fail(file, gp, "zipped lists have different lengths (" + lengths + ")");
      for (size_t i = 0; i < n; ++i) {
        std::vector<json> point;
        for (auto& c : columns) point.push_back(c[i]);
        a.points.push_back(std::move(point));
      }
      axes.push_back(std::move(a));
    }
  }

  // Derived seeds and replicates.
  std::string seed_param;
  int replicates = 1;
  if (e.contains("seeds")) {
    const std::string sp = Key(path, "seeds");
    const json& s = RequireObject(e["seeds"], file, sp);
    CheckKeys(s, {"param", "replicates"}, file, sp);
    seed_param = s.contains("param") ? RequireString(s["param"], file, Key(sp, "param")) : "seed";
    CheckParam(ctx, seed_param, json(1), Key(sp, "param"));
    if (seed_param[0] == '$') Fail(file, Key(sp, "param"), "the seed must be a command option");
    if (fixed.contains(seed_param) || swept.count(seed_param)) {
      Fail(file, Key(sp, "param"), "'" + seed_param + "' is derived here and set elsewhere too");
    }
    if (s.contains("replicates")) {
      const json& r = s["replicates"];
      if (!r.is_number_integer() || r.get<int64_t>() < 1 || r.get<int64_t>() > 10000) {
        Fail(file, Key(sp, "replicates"), "expected an integer from 1 to 10000");
      }
      replicates = r.get<int>();
    }
    if (replicates > 1) {
      if (fixed.contains("$replicate") || swept.count("$replicate")) {
        Fail(file, Key(sp, "replicates"), "$replicate is set by replicates and elsewhere too");
      }
      Axis a;
      a.keys = {"$replicate"};
      for (int r = 0; r < replicates; ++r) a.points.push_back({json(r)});
      axes.push_back(std::move(a));
      swept.insert("$replicate");
    }
    swept.insert(seed_param);
  }

  // Every "${name}" must name a variable.
  std::set<std::string> vars;
  for (const auto& [k, v] : fixed.items()) {
    if (k[0] == '$') vars.insert(k);
  }
  for (const std::string& k : swept) {
    if (k[0] == '$') vars.insert(k);
  }
  for (const auto& [k, v] : fixed.items()) CheckReferences(v, vars, file, origin[k]);
  for (const Axis& a : axes) {
    for (const auto& point : a.points) {
      for (size_t k = 0; k < a.keys.size(); ++k) {
        CheckReferences(point[k], vars, file, Key(path, "sweep") + "." + a.keys[k]);
      }
    }
  }

  // Required options.
  if (opts) {
    for (const std::string& r : opts->required) {
      if (ctx.managed.count(r)) continue;
      if (!fixed.contains(r) && !swept.count(r) && r != seed_param) {
        Fail(file, path,
             "missing parameter '" + r + "' (--" + r + " is required by '" + kind->name + "')");
      }
    }
  }

  if (e.contains("outputs")) {
    const std::string op = Key(path, "outputs");
    if (!e["outputs"].is_array()) {
      Fail(file, op,
           "bad type: expected a list like [\"png\", \"csv\"], got " + TypeName(e["outputs"]));
    }
    for (size_t i = 0; i < e["outputs"].size(); ++i) {
      const std::string o = RequireString(e["outputs"][i], file, Index(op, i));
      if (o != "png" && o != "csv")
        Fail(file, Index(op, i), "unknown output '" + o + "' (png, csv)");
      if ((o == "png" && !kind->png) || (o == "csv" && !kind->csv)) {
        Fail(file, Index(op, i), "'" + kind->name + "' writes no " + o);
      }
    }
  }
  std::vector<std::string> outputs;
  if (e.contains("outputs")) {
    for (const json& o : e["outputs"]) outputs.push_back(o.get<std::string>());
    std::sort(outputs.begin(), outputs.end());
    outputs.erase(std::unique(outputs.begin(), outputs.end()), outputs.end());
  }
  double timeout = 0;
  if (e.contains("timeout")) {
    const json& t = e["timeout"];
    if (!t.is_number() || !(t.get<double>() > 0)) {
      Fail(file, Key(path, "timeout"), "expected a number of seconds > 0");
    }
    timeout = t.get<double>();
  }
  if (e.contains("expect")) {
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
      ex.expect.push_back(std::move(x));
    }
  }
  if (e.contains("plots")) {
    const std::string pp = Key(path, "plots");
    if (!e["plots"].is_array()) Fail(file, pp, "bad type: expected a list of metric names");
    for (size_t i = 0; i < e["plots"].size(); ++i) {
      ex.plots.push_back(RequireString(e["plots"][i], file, Index(pp, i)));
    }
  }
  ex.swept.assign(swept.begin(), swept.end());

  // Cartesian product over the axes, the first axis slowest.
  int64_t total = 1;
  for (const Axis& a : axes) {
    total *= static_cast<int64_t>(a.points.size());
    if (total > kMaxRuns) Fail(file, path, "more than " + std::to_string(kMaxRuns) + " runs");
  }
  std::vector<size_t> at(axes.size(), 0);
  std::map<std::string, int> ids;
  for (int64_t n = 0; n < total; ++n) {
    json params = fixed;
    for (size_t a = 0; a < axes.size(); ++a) {
      for (size_t k = 0; k < axes[a].keys.size(); ++k) {
        params[axes[a].keys[k]] = axes[a].points[at[a]][k];
      }
    }
    json resolved = json::object();
    for (const auto& [k, v] : params.items()) resolved[k] = SubstituteAll(v, params);
    if (!seed_param.empty()) {
      const json basis = {{"base", base_seed},
                          {"command", kind->name},
                          {"params", resolved},
                          {"replicate", resolved.value("$replicate", json(0))}};
      resolved[seed_param] = static_cast<int64_t>(Fnv1a64(basis.dump()) & 0x7fffffffULL);
    }
    Run run;
    run.experiment = ex.name;
    run.experiment_index = static_cast<int>(ei);
    run.index = static_cast<int>(n);
    run.command = kind->name;
    run.params = std::move(resolved);
    run.outputs = outputs;
    run.timeout = timeout;
    run.id = HexId(Fnv1a64(run.Canonical().dump()));
    const auto [it, fresh] = ids.emplace(run.id, static_cast<int>(n));
    if (!fresh) {
      Fail(file, path,
           "runs " + std::to_string(it->second) + " and " + std::to_string(n) +
               " resolve to the same parameters " + run.params.dump());
    }
    ex.runs.push_back(std::move(run));
    for (size_t a = axes.size(); a-- > 0;) {
      if (++at[a] < axes[a].points.size()) break;
      at[a] = 0;
    }
  }
  return ex;
}

// Rejects objects that name a key twice (nlohmann keeps the last silently).
json ParseJsonStrict(const std::string& text, const std::string& file) {
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  json::parser_callback_t cb = [&](int, json::parse_event_t ev, json& parsed) {
    if (ev == json::parse_event_t::object_start) keys.emplace_back();
    if (ev == json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    if (ev == json::parse_event_t::key && !keys.empty() && duplicate.empty()) {
      const std::string k = parsed.get<std::string>();
      if (!keys.back().insert(k).second) duplicate = k;
    }
    return true;
  };
  json j;
  try {
    j = json::parse(text, cb, /*allow_exceptions=*/true, /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    int line = 1;
    for (size_t i = 0; i < std::min<size_t>(e.byte, text.size()); ++i) line += text[i] == '\n';
    std::string what = e.what();
    const size_t p = what.find("error");
    throw InputError(Where(file, line) + "not valid JSON (" +
                     (p == std::string::npos ? what : what.substr(p)) + ")");
  }
  if (!duplicate.empty()) {
    throw InputError(Where(file, 0, duplicate) + "duplicate key (an object names it twice)");
  }
  return j;
}

}  // namespace

const std::vector<CommandKind>& CommandKinds() {
  static const std::vector<CommandKind> kinds = {
      {"stability-map planar", {"stability-map", "planar"}, "--json", true, true, "", ""},
      {"stability-map rig", {"stability-map", "rig"}, "--json", true, true, "", ""},
      {"compare-bounds", {"compare-bounds"}, "--json", true, false, "", ""},
      {"gain-bounds planar", {"gain-bounds", "planar"}, "--json", true, true, "", ""},
      {"gain-bounds rig", {"gain-bounds", "rig"}, "--json", true, true, "", ""},
      {"margin", {"margin"}, "--json", false, false, "", ""},
      {"simulate-log", {"simulate-log"}, "", false, false, "--output", "log.csv"},
      {"calibrate", {"calibrate"}, "--report", false, false, "--output", "rig.json"},
      {"track-markers", {"track-markers"}, "", false, false, "--output", "log.csv"},
      {"servo", {"servo"}, "--json", true, true, "", ""},
      {"validate", {"validate"}, "--json", true, true, "", ""},
  };
  return kinds;
}

const CommandKind* FindCommandKind(const std::string& name) {
  for (const CommandKind& k : CommandKinds()) {
    if (k.name == name) return &k;
  }
  return nullptr;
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
  const CommandKind* kind = FindCommandKind(run.command);
  Require(kind != nullptr, "unknown command '" + run.command + "'");
  std::vector<std::string> args = kind->words;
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
  if (!kind->summary_flag.empty()) {
    args.push_back(kind->summary_flag + "=" + (dir / kSummaryFile).string());
  }
  for (const std::string& o : run.outputs) {
    if (o == "png") args.push_back("--png=" + (dir / kPngFile).string());
    if (o == "csv") args.push_back("--csv=" + (dir / kCsvFile).string());
  }
  if (!kind->output_flag.empty()) {
    args.push_back(kind->output_flag + "=" + (dir / kind->output_name).string());
  }
  return args;
}

Manifest ParseManifest(const std::string& text, const std::string& file,
                       const ManifestOptions& options) {
  options.Check();
  const json j = ParseJsonStrict(text, file);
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
  for (size_t i = 0; i < ex.size(); ++i) {
    m.experiments.push_back(ParseExperiment(ex[i], i, defaults, seed, file, options, &names));
  }
  return m;
}

Manifest ReadManifest(const std::string& path, const ManifestOptions& options) {
  return ParseManifest(ReadFile(path), path, options);
}

}  // namespace vergence::batch
