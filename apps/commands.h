// Each subcommand registers itself on the top-level app; the callbacks throw
// vergence::InputError for bad input (exit 2).
#pragma once

#include <CLI/CLI.hpp>

namespace vergence::cli {

void RegisterStabilityMap(CLI::App* app);
void RegisterCompareBounds(CLI::App* app);
void RegisterGainBounds(CLI::App* app);
void RegisterMargin(CLI::App* app);
void RegisterServo(CLI::App* app);
void RegisterValidate(CLI::App* app);
void RegisterReproduce(CLI::App* app);
void RegisterCalibrate(CLI::App* app);
void RegisterSimulateLog(CLI::App* app);
void RegisterTrackMarkers(CLI::App* app);
void RegisterBatch(CLI::App* app);  // batch and batch-merge
// Registers with the batch layer (batch::ProcessCommands()) every command a manifest
// may run, its options read from `app`'s parser; call after the Register* calls above.
void RegisterBatchCommands(const CLI::App* app);

// Thrown by a command that finished but must exit with `code` (e.g. 1: a batch
// expectation failed); main returns it.
struct ExitStatus {
  int code = 1;
};

}  // namespace vergence::cli
