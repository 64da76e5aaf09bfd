// Files and child processes for the end-to-end tests of the `vergence` binary.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace vergence::testing {

namespace fs = std::filesystem;

struct Result {
  int code = -1;  // exit status; -1 when the child did not exit normally
  std::string out, err;
};

// The whole file ("" when it cannot be read).
std::string Slurp(const fs::path& p);
// Writes `s` to `p` (binary).
void Spit(const fs::path& p, const std::string& s);
// `s` quoted for /bin/sh.
std::string Quote(const std::string& s);

// Runs a shell command line (in `cwd` when given), capturing stdout and stderr through
// scratch files in `dir` (removed afterwards).
Result Shell(const std::string& cmd, const fs::path& dir, const fs::path& cwd = {});

// Runs `child` in a forked process whose stdin, stdout and stderr are a pseudo-terminal
// (forkpty), as a command typed at a terminal; `out` is everything it wrote there (stdout
// and stderr together, with the terminal's "\r\n" for "\n"), `code` what it returned.
Result InTerminal(const std::function<int()>& child);
// A shell command line run under a pseudo-terminal (InTerminal).
Result ShellInTerminal(const std::string& cmd);

}  // namespace vergence::testing
