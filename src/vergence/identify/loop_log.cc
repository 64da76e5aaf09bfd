#include "vergence/identify/loop_log.h"

#include <array>
#include <cmath>

#include "vergence/io/csv.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/grid.h"

namespace vergence::identify {

LoopLog ParseLoopLogCsv(const std::string& text, const std::string& source) {
  LoopLog log;
  log.source = source;
  std::vector<std::string> header;
  int header_line = 0;
  std::array<int, 7> col{};  // t, u (3), r (3)
  for (const auto& [number, line] : io::CsvContentLines(text)) {
    const std::vector<io::CsvField> fields = io::SplitCsvLine(line);
    if (header.empty()) {
      for (const io::CsvField& f : fields) header.push_back(f.text);
      header_line = number;
      auto find = [&](const char* name) {
        for (size_t c = 0; c < header.size(); ++c) {
          if (header[c] == name) return static_cast<int>(c);
        }
        return -1;
      };
      const bool servo = find("x_hat") >= 0 && find("ux") >= 0;
      log.layout = servo ? "servo" : "generic";
      const std::array<const char*, 7> names =
          servo ? std::array<const char*, 7>{"t", "ux", "uy", "uz", "x", "y", "z"}
                : std::array<const char*, 7>{"t", "u_x", "u_y", "u_z", "r_x", "r_y", "r_z"};
      for (int k = 0; k < 7; ++k) {
        col[k] = find(names[k]);
        Require(col[k] >= 0,
                std::string("expected a header with columns t,u_x,u_y,u_z,r_x,r_y,r_z (or the "
                            "servo trajectory layout: t,...,x_hat,y_hat,z_hat,...,ux,uy,uz): no "
                            "column '") +
                    names[k] + "'",
                source, header_line);
      }
      continue;
    }
    Require(fields.size() == header.size(),
            "expected " + std::to_string(header.size()) + " fields, got " +
                std::to_string(fields.size()),
            source, number);
    auto num = [&, number = number](int c, bool may_be_empty) {
      const io::CsvField& f = fields[col[c]];
      if (may_be_empty && f.text.empty()) return double(NAN);
      std::string what = Where(source, number, header[col[c]]);
      what.resize(what.size() - 2);  // ParseDouble adds ": expected ..."
      return ParseDouble(f.text, what);
    };
    const double t = num(0, false);
    if (!log.t.empty()) {
      Require(t > log.t.back(),
              "time stamps out of order: expected t > " + std::to_string(log.t.back()) +
                  " s (the previous frame, line " + std::to_string(log.line.back()) + "), got " +
                  fields[col[0]].text,
              source, number, "t");
    }
    log.t.push_back(t);
    log.u.emplace_back(num(1, false), num(2, false), num(3, false));
    Eigen::Vector3d r(num(4, true), num(5, true), num(6, true));
    if (!r.allFinite()) r.setConstant(NAN);  // a frame is measured in all three or not at all
    log.r.push_back(r);
    log.line.push_back(number);
  }
  Require(!header.empty(), "empty file: expected a header t,u_x,u_y,u_z,r_x,r_y,r_z and frames",
          source);
  return log;
}

LoopLog ReadLoopLogCsv(const std::string& path) { return ParseLoopLogCsv(ReadFile(path), path); }

LoopLog LoopLogOfRun(const sim::ServoSummary& run, const std::string& source) {
  LoopLog log;
  log.source = source;
  log.layout = "servo";
  for (size_t i = 0; i < run.trajectory.size(); ++i) {
    const sim::ServoSample& p = run.trajectory[i];
    log.t.push_back(p.t);
    log.u.push_back(p.command);
    log.r.push_back(p.r);
    log.line.push_back(static_cast<int>(i) + 2);
  }
  return log;
}

}  // namespace vergence::identify
