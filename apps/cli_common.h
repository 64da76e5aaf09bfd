// Shared pieces of the command line: output flags, atomic multi-file output, and the
// small parsers that turn option strings into library types.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "vergence/io/rig_json.h"
#include "vergence/util/error.h"
#include "vergence/util/grid.h"
#include "vergence/util/units.h"

namespace vergence::cli {

// --png, --json and (with_csv) --csv as the map-writing commands take them. --threads is not
// among them: each command adds its own, with its own default (worker threads, 0 = all cores;
// Ceres threads in calibrate, default 1).
struct OutputFlags {
  std::string csv, png, json;
  bool Any() const { return !csv.empty() || !png.empty() || !json.empty(); }
};
void AddOutputFlags(CLI::App* app, OutputFlags* flags, bool with_csv = true);

// --quiet: no progress line. Commands that can run for seconds draw one on stderr when
// it is a terminal (util/progress.h); their library options take `progress = !*quiet`.
void AddQuietFlag(CLI::App* app, bool* quiet);

// Each line as "vergence: warning: LINE" on stderr.
void PrintWarnings(const std::vector<std::string>& warnings);

// io::ReadRig (a rig in vergence.rig/1 or another tool's format), printing on stderr what
// reading another tool's file left out.
io::RigFile ReadRigArg(const std::string& path, const geometry::RigCheckOptions& check = {});

// Checks up front that every output folder exists and that no two outputs share a
// path, so that bad paths fail before any work is done (exit 2).
void CheckOutputPaths(const std::vector<std::string>& paths);

// Files to write once every one of them has been computed: a failure while computing
// leaves no file behind, and each file is written atomically.
class PendingOutputs {
 public:
  void Add(std::string path, std::string content);
  void Add(std::string path, const std::vector<uint8_t>& bytes);
  void WriteAll();  // "-" goes to stdout, written last

 private:
  std::vector<std::pair<std::string, std::string>> files_;
};

// Parses an optional grid option: returns the axis, or throws naming `flag` when the
// option is required and absent.
GridAxis RequireAxis(const std::string& text, const std::string& flag, const std::string& why);

// "--perturb" help: the rig-parameter names and units, from the one table
// (geometry/rig_parameter.h).
std::string PerturbHelp();

// Restricts `option` to one of `choices`: any other value is refused while the command line
// is parsed (exit 2, before the checks of required options), with the nearest choices
// suggested ("--model: expected continuous or sampled, got 'sampeld'; did you mean
// 'sampled'?"). The choices are remembered for `vergence completion`. Returns `option`.
CLI::Option* Choices(CLI::Option* option, std::vector<std::string> choices);
// The choices given to `option` by Choices(), or nullptr.
const std::vector<std::string>* ChoicesOf(const CLI::Option* option);

// The models a map, margin or validation classifies: "continuous", "sampled".
const std::vector<std::string>& ModelNames();

// Degrees <-> radians.
using util::kDegToRad;

// Formats a count with thousands separators ("360,600").
std::string Thousands(int64_t n);

// Formats a rate as "123.4 M points/s".
std::string Rate(double points_per_second);

}  // namespace vergence::cli
