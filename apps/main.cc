// vergence: stereo rig calibration and stability analysis of stereo visual servoing.
//
// Exit codes: 0 success, 2 bad usage or bad input, 1 internal failure.
#include <string>
#include <vector>

#include "commands.h"
#include "vergence/plugins/plugins.h"

int main(int argc, char** argv) {
  // The libraries loaded on first use (plugins/plugins.h): the library modules' extension points
  // and the command line's calibration commands. The binary links both sides, so neither loads
  // a library that links it back.
  vergence::plugins::Install();
  vergence::cli::CalibrationCommands().Install(&vergence::plugins::LibrarySymbol);
  return vergence::cli::RunCommandLine(std::vector<std::string>(argv + 1, argv + argc));
}
