#include "shell.h"

#include <sys/wait.h>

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

}  // namespace vergence::testing
