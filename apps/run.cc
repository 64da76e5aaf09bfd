// The command line as a function: the binary's main and the batch runner's forked workers
// (runner.h BatchOptions::entry) run a command through RunCommandLine.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <map>
#include <new>
#include <set>
#include <string>
#include <vector>

#include "command_tree.h"
#include "commands.h"
#include "vergence/util/error.h"
#include "vergence/util/extension.h"

namespace vergence::cli {
namespace {

// "--x -3:3:241" -> "--x=-3:3:241": CLI11 would read "-3:3:241" as an option.
std::vector<std::string> JoinNegativeValues(const std::vector<std::string>& argv) {
  std::vector<std::string> args;
  const size_t argc = argv.size();
  for (size_t i = 0; i < argc; ++i) {
    std::string a = argv[i];
    const bool long_opt = a.size() > 2 && a.rfind("--", 0) == 0 && a.find('=') == std::string::npos;
    if (long_opt && i + 1 < argc) {
      const std::string next = argv[i + 1];
      if (IsNegativeValue(next)) {
        args.push_back(a + "=" + next);
        ++i;
        continue;
      }
    }
    args.push_back(a);
  }
  return args;
}

// The flag of library parameter `name` in the command that ran: the option "--NAME" with
// '_' as '-' (image_margin -> --image-margin) where the command has it, else the flag the
// table below gives where the command has that; else the field name as the library spells it.
std::string FlagOf(const CLI::App& app, const std::string& name) {
  // Parameters whose flag is not their name: the options-struct field on the left.
  static const std::map<std::string, std::string> kFlagOf = {
      {"truth", "--true"},
  };
  std::string dashed = "--" + name;
  std::replace(dashed.begin(), dashed.end(), '_', '-');
  const auto table = kFlagOf.find(name);
  for (const std::string& flag : {dashed, table == kFlagOf.end() ? dashed : table->second}) {
    for (const CLI::App* cmd : app.get_subcommands()) {
      for (const CLI::App* c = cmd; c != nullptr;) {
        if (c->get_option_no_throw(flag) != nullptr) return flag;
        const std::vector<CLI::App*> sub = c->get_subcommands();
        c = sub.empty() ? nullptr : sub.front();
      }
    }
  }
  return name;
}

// Which commands a command line needs besides this library's own (maps, bounds, margins,
// servo, validate): none for those and --version; a batch needs batch, and the calibration
// commands only if its manifest names one (loaded then: RegisterBatchCommands); completion,
// batch-merge, the calibration commands themselves, an unknown word (the suggestions need
// every command's name) and no command at all (the help lists them) need every command.
enum class Needs { kAnalysis, kBatch, kEvery };
Needs CommandsNeeded(const CLI::App& app, const std::vector<std::string>& args) {
  static const std::set<std::string> kEvery = {"batch-merge", "completion"};
  for (const std::string& a : args) {
    if (a == "--version") return Needs::kAnalysis;
    if (a.empty() || a[0] == '-') continue;
    if (a == "batch") return Needs::kBatch;
    if (kEvery.count(a) > 0) return Needs::kEvery;
    for (const CLI::App* cmd : Subcommands(app)) {
      if (cmd->check_name(a)) return Needs::kAnalysis;
    }
    return Needs::kEvery;
  }
  return Needs::kEvery;
}

// The commands of this library, in the order --help lists them.
void RegisterAnalysisCommands(CLI::App* app) {
  RegisterStabilityMap(app);
  RegisterAccuracyMap(app);
  RegisterCompareBounds(app);
  RegisterGainBounds(app);
  RegisterMargin(app);
  RegisterServo(app);
  RegisterValidate(app);
  RegisterIdentifyLoop(app);
}

// The calibration commands and reproduce (library cli_calibration) unless only a batch is
// needed, then batch and completion.
void RegisterOtherCommands(CLI::App* app, Needs needs) {
  if (needs == Needs::kEvery) RegisterCalibrationCommands(app);
  RegisterBatch(app);
  RegisterBatchCommands(app);
  RegisterCompletion(app);
}

}  // namespace

util::Extension& CalibrationCommands() {
  static util::Extension extension("cli_calibration");
  return extension;
}

void RegisterCalibrationCommands(CLI::App* app) {
  using Register = void(CLI::App*);
  CalibrationCommands().Function<Register>("vergence_register_calibration_commands")(app);
}

int RunCommandLine(const std::vector<std::string>& argv) {
  CLI::App app{
      "vergence: calibrate stereo camera rigs and analyse when stereo visual servoing stays\n"
      "stable under calibration error (Hager, Chang & Morse, 'Robot hand-eye coordination\n"
      "based on stereo vision'). Angles are in degrees, lengths in metres; a grid MIN:MAX:N\n"
      "is N samples from MIN to MAX inclusive. Exit codes: 0 ok, 2 bad input, 1 internal.",
      "vergence"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "vergence 0.1.0");
  std::vector<std::string> args = JoinNegativeValues(argv);
  try {
    RegisterAnalysisCommands(&app);
    if (const Needs needs = CommandsNeeded(app, args); needs != Needs::kAnalysis) {
      RegisterOtherCommands(&app, needs);
    }
  } catch (const std::exception& e) {  // a library missing from the installation
    std::cerr << "vergence: internal error: " << e.what() << "\n";
    return 1;
  }
  // An unknown command or option is named with the nearest known ones before CLI11 parses
  // (which would report a missing subcommand or required option instead).
  if (const std::string unknown = UnknownWord(app, args); !unknown.empty()) {
    std::cerr << "vergence: error: " << unknown << "\n";
    return 2;
  }
  std::reverse(args.begin(), args.end());  // CLI11 takes a reversed vector
  try {
    app.parse(args);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11's own messages ("--estimate is required", a refused choice) in vergence's form.
    std::cerr << "vergence: error: " << e.what() << "\nRun with --help for more information.\n";
    return 2;
  } catch (const ExitStatus& e) {
    return e.code;
  } catch (const InputError& e) {
    std::cerr << "vergence: error: "
              << e.Render([&](const std::string& name) { return FlagOf(app, name); }) << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    // Sizes are checked where they are known (grids); anything else that outgrows memory is
    // still an input too large for this machine, not a bug.
    std::cerr << "vergence: error: out of memory: the input asks for more memory than this "
                 "machine has; make it smaller (fewer grid samples, draws or log samples)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "vergence: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace vergence::cli
