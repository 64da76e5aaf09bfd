// vergence batch / batch-merge: run a manifest of experiments as child processes of this
// binary (resumable, parallel, sharded), and merge shard folders.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "cli_common.h"
#include "commands.h"
#include "vergence/batch/commands.h"
#include "vergence/batch/manifest.h"
#include "vergence/batch/runner.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct BatchArgs {
  std::string manifest, out, shard;
  int jobs = 0;
  int64_t max_runs = batch::ManifestOptions{}.max_runs;
  bool resume = false, force = false, dry_run = false, quiet = false;
};

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out;
  int64_t max_runs = batch::ManifestOptions{}.max_runs;
};

// What the batch must know about a command beyond its parser: the options through which
// it writes files, which the batch points into the run folder, and the file names there.
struct OutputFile {
  const char* option = "";  // long option name; "": none
  const char* file = "";
};
struct BatchCommand {
  const char* name;                 // its subcommand words, space-separated
  OutputFile summary;               // its JSON summary, the metrics of a run
  std::vector<OutputFile> outputs;  // what a manifest may ask for in "outputs"
  OutputFile result;                // a file it always writes
};

const std::vector<BatchCommand>& BatchCommands() {
  const OutputFile none, json{"json", batch::kSummaryFile}, png{"png", "plot.png"},
      csv{"csv", "data.csv"}, vti{"vti", "map.vti"};
  static const std::vector<BatchCommand> commands = {
      {"stability-map planar", json, {png, csv, vti}, none},
      {"stability-map rig", json, {png, csv, vti}, none},
      {"compare-bounds", json, {png}, none},
      {"gain-bounds planar", json, {png, csv}, none},
      {"gain-bounds rig", json, {png, csv}, none},
      {"margin", json, {}, none},
      {"simulate-log", none, {}, {"output", "log.csv"}},
      {"calibrate", {"report", batch::kSummaryFile}, {}, {"output", "rig.json"}},
      {"track-markers", none, {}, {"output", "log.csv"}},
      {"servo", json, {png, csv}, none},
      {"validate", json, {png, csv}, none},
  };
  return commands;
}

// The option of `cmd` that `f` names, with its other names; throws std::logic_error when
// the parser has no such option taking a value (the table above drifted from it).
std::optional<batch::OutputOption> OutputOptionOf(const CLI::App* cmd, const std::string& name,
                                                  const OutputFile& f) {
  if (std::string(f.option).empty()) return std::nullopt;
  const CLI::Option* opt = cmd->get_option_no_throw(std::string("--") + f.option);
  if (opt == nullptr || opt->get_expected_max() == 0) {
    throw std::logic_error("batch: '" + name + "' has no option --" + f.option +
                           " taking a file name");
  }
  batch::OutputOption o{f.option, {}, f.file};
  for (const std::string& n : opt->get_lnames()) {
    if (n != f.option) o.aliases.push_back(n);
  }
  for (const std::string& n : opt->get_snames()) o.aliases.push_back(n);
  return o;
}

// The command of these space-separated words under `root`, or nullptr.
const CLI::App* FindCommand(const CLI::App* root, const std::string& words) {
  std::istringstream in(words);
  const CLI::App* cmd = root;
  try {
    for (std::string w; in >> w;) cmd = cmd->get_subcommand(w);
  } catch (const CLI::OptionNotFound&) {
    return nullptr;
  }
  return cmd;
}

// A command as the batch sees it: words and options read from the real parser, so that
// a manifest's parameter names are checked before anything runs.
batch::CommandSpec SpecOf(const CLI::App* root, const BatchCommand& c) {
  batch::CommandSpec spec;
  spec.name = c.name;
  std::istringstream words(c.name);
  for (std::string w; words >> w;) spec.words.push_back(w);
  const CLI::App* cmd = FindCommand(root, c.name);
  if (cmd == nullptr) throw std::logic_error("batch: no command '" + spec.name + "' to register");
  batch::CommandOptions o;
  for (const CLI::Option* opt : cmd->get_options()) {
    // Flags (add_flag, with or without a variable) expect no argument.
    const bool value = opt->get_expected_max() != 0;
    std::vector<std::string> names = opt->get_lnames();
    for (const std::string& s : opt->get_snames()) names.push_back(s);
    for (const std::string& n : names) {
      if (n == "help") continue;
      o.takes_value[n] = value;
    }
    if (opt->get_required() && !opt->get_lnames().empty()) {
      o.required.push_back(opt->get_lnames().front());
    }
  }
  spec.options = std::move(o);
  spec.summary = OutputOptionOf(cmd, spec.name, c.summary);
  for (const OutputFile& f : c.outputs) spec.outputs.push_back(*OutputOptionOf(cmd, spec.name, f));
  spec.result = OutputOptionOf(cmd, spec.name, c.result);
  spec.seed_option = "seed";
  return spec;
}

// The running binary itself: a forked child execs /proc/self/exe, which stays valid
// even when the file is rebuilt or replaced while the batch runs.
std::string SelfExe() {
  Require(::access("/proc/self/exe", X_OK) == 0,
          "cannot find the vergence binary (/proc/self/exe is not available)");
  return "/proc/self/exe";
}

void PrintFailures(const std::vector<batch::ExpectationFailure>& failures,
                   const std::vector<std::string>& failed_runs) {
  for (const std::string& f : failed_runs) std::cerr << "vergence: run failed: " << f << "\n";
  for (const batch::ExpectationFailure& f : failures) {
    std::cerr << "vergence: expectation failed: " << f.Message() << "\n";
  }
}

void RunBatch(const BatchArgs& a) {
  Require(!(a.resume && a.force), "give at most one of --resume and --force");
  batch::ManifestOptions mo;
  mo.max_runs = a.max_runs;
  const batch::Manifest m = batch::ReadManifest(a.manifest, mo);
  batch::BatchOptions o;
  o.out_dir = a.out.empty() ? "batch-" + std::filesystem::path(a.manifest).stem().string() : a.out;
  o.jobs =
      a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  o.force = a.force;
  o.progress = !a.quiet;
  if (!a.shard.empty()) {
    o.shard = batch::ParseShard(a.shard);
  } else if (auto s = batch::ShardFromSlurm([](const char* n) { return std::getenv(n); })) {
    o.shard = *s;
  }
  o.Check();
  if (a.dry_run) {
    std::cout << batch::DryRun(m, o);
    return;
  }
  Require(!std::filesystem::exists(o.out_dir) || std::filesystem::is_directory(o.out_dir),
          o.out_dir + ": exists and is not a folder");
  const std::filesystem::path parent = std::filesystem::absolute(o.out_dir).parent_path();
  Require(
      std::filesystem::is_directory(parent),
      o.out_dir + ": cannot create the output folder ('" + parent.string() + "' does not exist)");
  o.executable = SelfExe();
  // Each run is a fork of this process calling the command line directly; with
  // VERGENCE_BATCH_EXEC=1 each run execs the binary instead (the old way, for comparison).
  const char* exec_runs = std::getenv("VERGENCE_BATCH_EXEC");
  if (exec_runs == nullptr || std::string(exec_runs) != "1") o.entry = RunCommandLine;
  const batch::BatchSummary s = batch::RunBatch(m, o, std::cerr);
  std::fprintf(stderr,
               "batch: %d run(s) selected: %d skipped (complete), %d ran (%d ok, %d failed), "
               "%d busy elsewhere, %d without result; %.1f s\n",
               s.selected, s.skipped, s.ran, s.ok, s.failed, s.busy, s.missing, s.seconds);
  std::fprintf(stderr, "batch: results in %s%s\n", s.results_file.c_str(),
               o.shard.Sharded() ? " (combine the shards with vergence batch-merge)" : "");
  PrintFailures(s.expectation_failures, s.failed_runs);
  if (s.interrupted) {
    // 128 + the signal, as a shell reports a command it killed: 130 for SIGINT, 143 for
    // SIGTERM (what Slurm sends at preemption and at the time limit).
    std::cerr << "vergence: interrupted by " << (s.stop_signal == SIGINT ? "SIGINT" : "SIGTERM")
              << "; " << s.interrupted_runs
              << " run(s) in flight recorded as interrupted; rerun the same command to resume\n";
    throw ExitStatus{128 + (s.stop_signal == SIGINT ? SIGINT : SIGTERM)};
  }
  if (!s.expectation_failures.empty() || !s.failed_runs.empty() || s.missing > 0) {
    std::cerr << "vergence: batch: " << s.expectation_failures.size() << " failed expectation(s), "
              << s.failed_runs.size() << " failed run(s), " << s.missing
              << " run(s) without result\n";
    throw ExitStatus{1};
  }
}

void RunMerge(const MergeArgs& a) {
  std::string out = a.out;
  if (out.empty()) {
    Require(a.dirs.size() == 1, "batch-merge: give --out DIR when merging several folders");
    out = a.dirs.front();
  }
  batch::ManifestOptions mo;
  mo.max_runs = a.max_runs;
  const batch::MergeSummary s = batch::MergeBatches(a.dirs, out, mo);
  std::fprintf(stderr, "batch-merge: %d run(s): %d ok, %d failed, %d without result (%d copied)\n",
               s.total, s.ok, s.failed, s.missing, s.copied);
  std::fprintf(stderr, "batch-merge: results in %s\n",
               (std::filesystem::path(out) / "results.csv").c_str());
  PrintFailures(s.expectation_failures, s.failed_runs);
  // The runs without a result by id (a shard not merged, a run folder lost), so that they can
  // be rerun; results.csv marks them "missing".
  constexpr size_t kListed = 20;
  for (size_t i = 0; i < s.missing_runs.size() && i < kListed; ++i) {
    std::cerr << "vergence: no result: " << s.missing_runs[i] << "\n";
  }
  if (s.missing_runs.size() > kListed) {
    std::cerr << "vergence: no result: ... and " << s.missing_runs.size() - kListed
              << " more (status \"missing\" in results.csv)\n";
  }
  if (!s.expectation_failures.empty() || !s.failed_runs.empty() || s.missing > 0) {
    std::cerr << "vergence: batch-merge: " << s.expectation_failures.size()
              << " failed expectation(s), " << s.failed_runs.size() << " failed run(s), "
              << s.missing << " run(s) without result\n";
    throw ExitStatus{1};
  }
}

}  // namespace

void RegisterBatch(CLI::App* app) {
  auto a = std::make_shared<BatchArgs>();
  CLI::App* cmd = app->add_subcommand(
      "batch",
      "Run a manifest of experiments (vergence.batch/1 JSON: commands, parameters as on\n"
      "the command line, sweeps, expectations). Each run is a child process writing into\n"
      "DIR/<experiment>/<id>/ (params.json, outputs, done.json last); reruns skip complete\n"
      "runs. Writes DIR/results.csv, DIR/report.md (plots in DIR/plots) and DIR/report.html\n"
      "(the same results to explore in a browser: the runs sortable and filtered, the plots\n"
      "interactive). Exit 1 when a run or an expectation fails. Shards: --shard I/N, or\n"
      "SLURM_ARRAY_TASK_ID with SLURM_ARRAY_TASK_MIN/MAX or _COUNT; combine shards with\n"
      "batch-merge.");
  cmd->add_option("manifest", a->manifest, "the manifest (JSON)")->required();
  cmd->add_option("--out", a->out, "output folder (default batch-<manifest name>)");
  cmd->add_option("--jobs", a->jobs, "runs at once (default: the number of cores)");
  cmd->add_option("--shard", a->shard, "run shard I of N (I/N, 1 <= I <= N)");
  cmd->add_flag("--resume", a->resume, "skip complete runs (the default)");
  cmd->add_flag("--force", a->force, "rerun every run, complete or not");
  cmd->add_flag("--dry-run", a->dry_run, "list the runs and their command lines; run nothing");
  cmd->add_option("--max-runs", a->max_runs,
                  "refuse a manifest that expands to more runs (default 100000)");
  AddQuietFlag(cmd, &a->quiet);
  cmd->callback([a] { RunBatch(*a); });

  auto m = std::make_shared<MergeArgs>();
  CLI::App* merge = app->add_subcommand(
      "batch-merge",
      "Combine batch folders (shards of one manifest) into one results.csv / report.md /\n"
      "report.html, identical to a single-process run; run folders are copied into --out.");
  merge->add_option("dirs", m->dirs, "batch output folders")->required();
  merge->add_option("--out", m->out, "output folder (default: the folder, when only one)");
  merge->add_option("--max-runs", m->max_runs,
                    "the limit the batch ran with, if raised (default 100000)");
  merge->callback([m] { RunMerge(*m); });
}

void RegisterBatchCommands(const CLI::App* app) {
  // Once per process: a batch's forked runs (RunCommandLine again) keep the parent's registry.
  batch::CommandRegistry& registry = batch::ProcessCommands();
  if (!registry.empty()) return;
  // The commands `app` lacks are cli_calibration's: deferred, so that a batch of analysis
  // runs never loads Ceres and OpenCV (20 ms at start, and every fork copies their
  // mappings); the first manifest that names one loads the library into a parser of its
  // own, read for the specs only.
  auto load = [&registry] {
    static CLI::App library_commands;
    RegisterCalibrationCommands(&library_commands);
    for (const BatchCommand& c : BatchCommands()) {
      if (FindCommand(&library_commands, c.name)) registry.Register(SpecOf(&library_commands, c));
    }
  };
  for (const BatchCommand& c : BatchCommands()) {
    if (FindCommand(app, c.name)) {
      registry.Register(SpecOf(app, c));
    } else {
      std::vector<std::string> outputs;
      for (const OutputFile& f : c.outputs) outputs.push_back(f.option);
      registry.Defer(c.name, std::move(outputs), load);
    }
  }
}

}  // namespace vergence::cli
