// Batch manifests: experiments (a registered command, commands.h, with parameters
// exactly as on its command line) and sweeps over them, resolved into runs with stable
// ids. The commands, their options and their outputs come from the CommandRegistry the
// app fills in; nothing here knows one by name.
//
// Manifest (`vergence.batch/1`, JSON; `//` comments allowed):
//   {
//     "format": "vergence.batch/1",          optional
//     "title": "...", "seed": 0,             optional; seed is the base of derived seeds
//     "defaults": {PARAM: VALUE, ...},       parameters shared by every experiment
//     "experiments": [{
//       "name": "NAME",                       folder name: [A-Za-z0-9_.-], unique
//       "command": "COMMAND",                 a registered command's name (CommandSpec)
//       "params": {PARAM: VALUE, ...},        overrides defaults
//       "sweep": {PARAM: LIST | RANGE, ...},  cartesian product (keys in sorted order)
//       "zip": {PARAM: LIST | RANGE, ...} | [{...}, ...],  equal lengths, advanced together
//       "seeds": {"param": OPTION, "replicates": 1},       derived per-run seeds (OPTION
//                                             defaults to the command's seed_option)
//       "outputs": [OUTPUT, ...],             extra outputs written into the run folder
//                                             (option names in the command's outputs)
//       "expect": {METRIC: CONDITION | [CONDITION, ...]},
//       "plots": [METRIC, ...],               metrics to plot (default: every varying one)
//       "timeout": SECONDS, "description": "...",
//       "expected_seconds": SECONDS           how long a run is expected to take: a hint for
//                                             the start order before a batch has timed it
//     }]
//   }
// VALUE: number, string, true (a flag), false (left out), or a list of numbers/strings
// (joined with commas: [15, -15] -> "15,-15"). LIST: a non-empty JSON array of VALUEs.
// RANGE: {"from": A, "to": B, "step": S}: A, A+S, ... up to B inclusive, stepped in exact
// decimals (0.1 steps give 0.1, 0.2, 0.3, never 0.30000000000000004).
// A key starting with '$' is a variable: not passed to the command, substituted into
// string values as "${name}" ("OPTION": "x=${A}"). "${run_dir}" is the run's
// folder (substituted last; not part of the id).
// Numbers equal to an integer are stored as integers, so 15 and 15.0 are the same run.
// CONDITION: "OP NUMBER" (OP one of >= <= > < == !=), or a JSON number/bool/string that
// the metric must equal.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vergence/batch/commands.h"

namespace vergence::batch {

// One condition on a metric.
struct Condition {
  std::string op;        // ">=", "<=", ">", "<", "==", "!="
  nlohmann::json value;  // number, bool or string (strings and bools: == / != only)
  std::string text;      // as written, for messages
};
struct Expectation {
  std::string metric;  // flattened metric name: "a.b" for {"a": {"b": ...}} in the summary
  std::vector<Condition> conditions;
};

// A resolved run.
struct Run {
  std::string experiment;                   // experiment name
  int experiment_index = 0;                 // position in the manifest
  int index = 0;                            // position in the experiment's expansion order
  std::string command;                      // the registered command's name
  std::shared_ptr<const CommandSpec> spec;  // that command (never null in a parsed run)
  nlohmann::json params;             // resolved parameters (object); variables keep their '$'
  std::vector<std::string> outputs;  // option names of the command's outputs, sorted
  std::string id;                    // 16 hex digits
  double timeout = 0;                // seconds, 0 = none
  double expected_seconds = 0;       // the manifest's hint, s; 0 = none (runner.h StartOrder)
  // The canonical object the id hashes: {"command", "params", "outputs"}.
  nlohmann::json Canonical() const;
};

struct Experiment {
  std::string name, command, description;
  std::vector<std::string> swept;  // swept parameter names (variables with '$'), sorted
  std::vector<Expectation> expect;
  std::vector<std::string> plots;
  std::vector<Run> runs;  // in expansion order
};

struct Manifest {
  std::string file;  // where it was read from ("" for text)
  std::string title;
  nlohmann::json json;  // the manifest as parsed (canonical key order)
  std::vector<Experiment> experiments;
  // Every run, sorted by experiment (manifest order) then id.
  std::vector<const Run*> AllRuns() const;
};

struct ManifestOptions {
  // The commands a manifest may name, with their options and outputs; nullptr: the
  // process's registry (ProcessCommands(), filled by the app at start-up).
  const CommandRegistry* commands = nullptr;
  const CommandRegistry& Commands() const;
  // The most runs a manifest may expand to (a typo in a sweep can ask for billions);
  // `vergence batch --max-runs` raises it.
  int64_t max_runs = 100000;
  void Check() const;  // throws InputError
};

// Parses and validates a manifest; every error throws InputError naming `file` and the
// JSON path (e.g. "experiments[2].sweep.x"), before anything runs.
Manifest ParseManifest(const std::string& text, const std::string& file,
                       const ManifestOptions& options = {});
Manifest ReadManifest(const std::string& path, const ManifestOptions& options = {});

// 64-bit FNV-1a, and as 16 lower-case hex digits.
uint64_t Fnv1a64(const std::string& bytes);
std::string HexId(uint64_t h);

// A parameter value as it appears on the command line (numbers shortest round-trip,
// lists comma-joined).
std::string FormatValue(const nlohmann::json& v);

// The command line arguments after the program name: subcommand words, then
// "--name=value" per parameter (sorted by name; true -> "--name", false -> left out;
// variables left out), then the command's output options (CommandSpec) pointing into
// `run_dir`: the summary, the requested outputs, the result.
std::vector<std::string> BuildArgs(const Run& run, const std::string& run_dir);

// File names inside a run folder (kSummaryFile: commands.h; the command's outputs:
// its CommandSpec).
inline constexpr char kParamsFile[] = "params.json";
inline constexpr char kDoneFile[] = "done.json";
inline constexpr char kStdoutFile[] = "stdout.txt";
inline constexpr char kStderrFile[] = "stderr.txt";

}  // namespace vergence::batch
