#include "cli_common.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

#include "vergence/geometry/rig_parameter.h"
#include "vergence/plugins/rig_loader.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/suggest.h"

namespace vergence::cli {

void AddOutputFlags(CLI::App* app, OutputFlags* flags, bool with_csv) {
  if (with_csv) {
    app->add_option("--csv", flags->csv, "write the map as CSV (x,y,z,valid,stable,eigenvalues)");
  }
  app->add_option("--png", flags->png, "write a PNG figure");
  app->add_option("--json", flags->json, "write the JSON summary ('-' for standard output)");
}

namespace {

std::map<const CLI::Option*, std::vector<std::string>>& ChoiceRegistry() {
  static std::map<const CLI::Option*, std::vector<std::string>> registry;
  return registry;
}

}  // namespace

CLI::Option* Choices(CLI::Option* option, std::vector<std::string> choices) {
  auto check = [choices](std::string& value) -> std::string {
    try {
      util::ParseChoice("", value, choices);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  option->check(CLI::Validator(check, "", "choice"));
  ChoiceRegistry()[option] = std::move(choices);
  return option;
}

const std::vector<std::string>* ChoicesOf(const CLI::Option* option) {
  const auto it = ChoiceRegistry().find(option);
  return it == ChoiceRegistry().end() ? nullptr : &it->second;
}

const std::vector<std::string>& ModelNames() {
  static const std::vector<std::string> names = {"continuous", "sampled"};
  return names;
}

void AddQuietFlag(CLI::App* app, bool* quiet) {
  app->add_flag("-q,--quiet", *quiet,
                "no progress line (one is drawn on stderr only when it is a terminal)");
}

void PrintWarnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::cerr << "vergence: warning: " << w << "\n";
}

io::RigFile ReadRigArg(const std::string& path, const geometry::RigCheckOptions& check) {
  io::RigFile f = plugins::ReadRig(path, check);
  PrintWarnings(f.warnings);
  return f;
}

void CheckOutputPaths(const std::vector<std::string>& paths) {
  std::set<std::string> seen;
  for (const std::string& p : paths) {
    if (p.empty() || p == "-") continue;
    const std::string canon = std::filesystem::absolute(p).lexically_normal().string();
    Require(seen.insert(canon).second, p + ": the same output file is given twice");
    const std::filesystem::path parent = std::filesystem::absolute(p).parent_path();
    Require(std::filesystem::is_directory(parent),
            p + ": cannot write output file (folder '" + parent.string() + "' does not exist)");
    Require(!std::filesystem::is_directory(p), p + ": is a folder; expected a file name");
  }
}

void PendingOutputs::Add(std::string path, std::string content) {
  if (path.empty()) return;
  files_.emplace_back(std::move(path), std::move(content));
}

void PendingOutputs::Add(std::string path, const std::vector<uint8_t>& bytes) {
  Add(std::move(path), std::string(bytes.begin(), bytes.end()));
}

void PendingOutputs::WriteAll() {
  for (const auto& [path, content] : files_) {
    if (path != "-") WriteFileAtomic(path, content);
  }
  for (const auto& [path, content] : files_) {
    if (path == "-") WriteFileAtomic(path, content);
  }
  files_.clear();
}

GridAxis RequireAxis(const std::string& text, const std::string& flag, const std::string& why) {
  Require(!text.empty(), flag + " MIN:MAX:N is required " + why);
  return ParseGridAxis(text, flag);
}

std::string Thousands(int64_t n) {
  std::string s = std::to_string(n < 0 ? -n : n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(i, ",");
  return (n < 0 ? "-" : "") + s;
}

std::string Rate(double pps) {
  char buf[64];
  if (pps >= 1e6) {
    std::snprintf(buf, sizeof(buf), "%.1f M points/s", pps / 1e6);
  } else {
    std::snprintf(buf, sizeof(buf), "%.0f points/s", pps);
  }
  return buf;
}

std::string PerturbHelp() {
  std::string names;
  for (const geometry::ParameterInfo& p : geometry::ParameterTable()) {
    if (p.kind == geometry::ParameterKind::kInward) continue;
    names += (names.empty() ? "" : ", ") + std::string(p.name) + " (" + p.unit + ")";
  }
  return "true rig = estimate perturbed by SPEC: CAM.NAME=VALUE,... (CAM a camera name or "
         "number; NAME: " +
         names + ") or inward=DEG; docs/formats.md, 'Rig parameters'";
}

}  // namespace vergence::cli
