// vergence: stereo rig calibration and stability analysis of stereo visual servoing.
//
// Exit codes: 0 success, 2 bad usage or bad input, 1 internal failure.
#include <string>
#include <vector>

#include "commands.h"

int main(int argc, char** argv) {
  return vergence::cli::RunCommandLine(std::vector<std::string>(argv + 1, argv + argc));
}
