// Each subcommand registers itself on the top-level app; the callbacks throw
// vergence::InputError for bad input (exit 2).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "vergence/util/extension.h"

namespace vergence::cli {

void RegisterStabilityMap(CLI::App* app);
void RegisterAccuracyMap(CLI::App* app);
void RegisterCompareBounds(CLI::App* app);
void RegisterGainBounds(CLI::App* app);
void RegisterMargin(CLI::App* app);
void RegisterServo(CLI::App* app);
void RegisterIdentifyLoop(CLI::App* app);
void RegisterValidate(CLI::App* app);
void RegisterReproduce(CLI::App* app);
void RegisterCalibrate(CLI::App* app);
void RegisterSimulateLog(CLI::App* app);
void RegisterPlanCalibration(CLI::App* app);
void RegisterTrackMarkers(CLI::App* app);
void RegisterConvert(CLI::App* app);
void RegisterImportRecording(CLI::App* app);
void RegisterBoard(CLI::App* app);
void RegisterBatch(CLI::App* app);  // batch and batch-merge
// Library cli_calibration registers RegisterReproduce, RegisterCalibrate, RegisterSimulateLog,
// RegisterPlanCalibration, RegisterTrackMarkers and RegisterConvert through its entry
// vergence_register_calibration_commands; RegisterCalibrationCommands resolves it through the
// extension point CalibrationCommands (which the binary's main fills: plugins/plugins.h) and
// calls it (throws std::runtime_error when the library cannot be loaded).
util::Extension& CalibrationCommands();
void RegisterCalibrationCommands(CLI::App* app);
// Registers with the batch layer (batch::ProcessCommands()) every command a manifest may run,
// its options read from `app`'s parser; call after the Register* calls above. The commands
// `app` lacks (cli_calibration's, when it was not loaded) are deferred: the first manifest that
// names one loads the library (batch::CommandRegistry::Defer).
void RegisterBatchCommands(const CLI::App* app);

// Runs one command line (the words after the program name) as the binary does: parses,
// runs, prints errors, and returns the exit code (0 ok, 2 bad input, 1 internal failure).
// The commands of cli_calibration (calibrate, simulate-log, track-markers, reproduce) are
// registered only when the command line needs them, so that the analysis commands never
// load Ceres or OpenCV.
int RunCommandLine(const std::vector<std::string>& args);

// Thrown by a command that finished but must exit with `code` (e.g. 1: a batch
// expectation failed); main returns it.
struct ExitStatus {
  int code = 1;
};

}  // namespace vergence::cli
