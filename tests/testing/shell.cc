#include "shell.h"

#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace vergence::testing {

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void Spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

Result Shell(const std::string& cmd, const fs::path& dir, const fs::path& cwd) {
  const fs::path out = dir / "_out.txt", err = dir / "_err.txt";
  std::string line = cmd + " >" + Quote(out.string()) + " 2>" + Quote(err.string());
  if (!cwd.empty()) line = "cd " + Quote(cwd.string()) + " && " + line;
  const int st = std::system(line.c_str());
  Result r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = Slurp(out);
  r.err = Slurp(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

Result InTerminal(const std::function<int()>& child) {
  Result r;
  int master = -1;
  // Nothing buffered in this process may reach the child's terminal (a test runner's own
  // output not yet flushed, e.g. with --gtest_brief, would be written there by the child).
  std::fflush(nullptr);
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  if (pid < 0) return r;
  if (pid == 0) {
    const int code = child();
    std::fflush(nullptr);
    ::_exit(code);
  }
  // Read until the child closes the terminal (EIO on Linux once the slave side is gone).
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(master, buf, sizeof(buf));
    if (n > 0) {
      r.out.append(buf, static_cast<size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;
    }
  }
  ::close(master);
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

Result ShellInTerminal(const std::string& cmd) {
  return InTerminal([&] {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    return 127;
  });
}

}  // namespace vergence::testing
