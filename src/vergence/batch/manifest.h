// Batch manifests: experiments (a `vergence` command kind with parameters exactly as on
// its command line) and sweeps over them, resolved into runs with stable ids.
//
// Manifest (`vergence.batch/1`, JSON; `//` comments allowed):
//   {
//     "format": "vergence.batch/1",          optional
//     "title": "...", "seed": 0,             optional; seed is the base of derived seeds
//     "defaults": {PARAM: VALUE, ...},       parameters shared by every experiment
//     "experiments": [{
//       "name": "cmp",                        folder name: [A-Za-z0-9_.-], unique
//       "command": "compare-bounds",          a CommandKind name ("stability-map planar", ...)
//       "params": {PARAM: VALUE, ...},        overrides defaults
//       "sweep": {PARAM: LIST | RANGE, ...},  cartesian product (keys in sorted order)
//       "zip": {PARAM: LIST | RANGE, ...} | [{...}, ...],  equal lengths, advanced together
//       "seeds": {"param": "seed", "replicates": 1},       derived per-run seeds
//       "outputs": ["png", "csv"],            extra outputs written into the run folder
//       "expect": {METRIC: CONDITION | [CONDITION, ...]},
//       "plots": [METRIC, ...],               metrics to plot (default: every varying one)
//       "timeout": SECONDS, "description": "..."
//     }]
//   }
// VALUE: number, string, true (a flag), false (left out), or a list of numbers/strings
// (joined with commas: [15, -15] -> "15,-15"). LIST: a non-empty JSON array of VALUEs.
// RANGE: {"from": A, "to": B, "step": S}: A, A+S, ... up to B inclusive, stepped in exact
// decimals (0.1 steps give 0.1, 0.2, 0.3, never 0.30000000000000004).
// A key starting with '$' is a variable: not passed to the command, substituted into
// string values as "${name}" ("perturb": "inward=${A}"). "${run_dir}" is the run's
// folder (substituted last; not part of the id).
// Numbers equal to an integer are stored as integers, so 15 and 15.0 are the same run.
// CONDITION: "OP NUMBER" (OP one of >= <= > < == !=), or a JSON number/bool/string that
// the metric must equal.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vergence::batch {

// A subcommand the batch can run: its words on the command line and how it writes
// its outputs.
struct CommandKind {
  std::string name;                // "stability-map planar"
  std::vector<std::string> words;  // {"stability-map", "planar"}
  std::string summary_flag;        // "--json" / "--report" / "" (no JSON summary)
  bool png = false, csv = false;   // takes --png / --csv
  std::string output_flag;         // "--output" when the command's result is a file
  std::string output_name;         // file name of that output in the run folder
};

// Every command kind the batch knows.
const std::vector<CommandKind>& CommandKinds();
// The kind named `name`, or nullptr.
const CommandKind* FindCommandKind(const std::string& name);

// The options a command accepts (long names without dashes -> takes a value), and which
// are required; filled from the real command line parser by the app. An empty catalog
// skips the check.
struct CommandOptions {
  std::map<std::string, bool> takes_value;
  std::vector<std::string> required;
};
using CommandCatalog = std::map<std::string, CommandOptions>;

// One condition on a metric.
struct Condition {
  std::string op;        // ">=", "<=", ">", "<", "==", "!="
  nlohmann::json value;  // number, bool or string (strings and bools: == / != only)
  std::string text;      // as written, for messages
};
struct Expectation {
  std::string metric;  // flattened metric name, e.g. "agreement" or "sampled.stable_fraction"
  std::vector<Condition> conditions;
};

// A resolved run.
struct Run {
  std::string experiment;            // experiment name
  int experiment_index = 0;          // position in the manifest
  int index = 0;                     // position in the experiment's expansion order
  std::string command;               // CommandKind name
  nlohmann::json params;             // resolved parameters (object); variables keep their '$'
  std::vector<std::string> outputs;  // "png", "csv"
  std::string id;                    // 16 hex digits
  double timeout = 0;                // seconds, 0 = none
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
  CommandCatalog catalog;  // empty: parameter names are not checked
  // Throws InputError when inconsistent (nothing to check yet; kept for symmetry).
  void Check() const {}
};

// Parses and validates a manifest; every error throws InputError naming `file` and the
// JSON path (e.g. "experiments[2].sweep.alpha"), before anything runs.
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
// variables left out), then the output flags pointing into `run_dir`.
std::vector<std::string> BuildArgs(const Run& run, const std::string& run_dir);

// File names inside a run folder.
inline constexpr char kParamsFile[] = "params.json";
inline constexpr char kDoneFile[] = "done.json";
inline constexpr char kSummaryFile[] = "summary.json";
inline constexpr char kPngFile[] = "plot.png";
inline constexpr char kCsvFile[] = "data.csv";
inline constexpr char kStdoutFile[] = "stdout.txt";
inline constexpr char kStderrFile[] = "stderr.txt";

}  // namespace vergence::batch
