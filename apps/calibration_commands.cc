// The library cli_calibration: the commands that need Ceres, OpenCV's vision code or the
// rig formats of other tools (convert),
// registered by RunCommandLine (run.cc) when a command line needs them.
#include "commands.h"

extern "C" void vergence_register_calibration_commands(CLI::App* app) {
  vergence::cli::RegisterReproduce(app);
  vergence::cli::RegisterCalibrate(app);
  vergence::cli::RegisterSimulateLog(app);
  vergence::cli::RegisterPlanCalibration(app);
  vergence::cli::RegisterImportRecording(app);
  vergence::cli::RegisterBoard(app);
  vergence::cli::RegisterTrackMarkers(app);
  vergence::cli::RegisterConvert(app);
}
