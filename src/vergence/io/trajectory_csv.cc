#include "vergence/io/trajectory_csv.h"

#include <cmath>

#include "vergence/io/csv.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/format.h"
#include "vergence/util/grid.h"

namespace vergence::io {
namespace {
constexpr const char* kColumns[8] = {"t", "x", "y", "z", "qw", "qx", "qy", "qz"};
constexpr double kUnitTolerance = 1e-3;
}  // namespace

Trajectory ParseTrajectoryCsv(const std::string& text, const std::string& source) {
  Trajectory out;
  out.source = source;
  std::vector<std::string> header;
  int col[8];
  for (const auto& [number, line] : CsvContentLines(text)) {
    std::vector<std::string> fields;
    for (const CsvField& f : SplitCsvLine(line)) fields.push_back(f.text);
    if (header.empty()) {
      header = fields;
      for (int c = 0; c < 8; ++c) {
        col[c] = -1;
        for (size_t h = 0; h < header.size(); ++h) {
          if (header[h] == kColumns[c]) col[c] = static_cast<int>(h);
        }
        Require(col[c] >= 0,
                std::string("expected a header naming t,x,y,z,qw,qx,qy,qz (column '") +
                    kColumns[c] + "' is missing)",
                source, number);
      }
      continue;
    }
    Require(fields.size() == header.size(),
            "expected " + std::to_string(header.size()) + " fields, got " +
                std::to_string(fields.size()),
            source, number);
    double v[8];
    for (int c = 0; c < 8; ++c) {
      std::string what = Where(source, number, kColumns[c]);
      what.resize(what.size() - 2);  // ParseDouble adds ": expected ..."
      v[c] = ParseDouble(fields[col[c]], what);
      Require(std::isfinite(v[c]), "expected a finite number, got '" + fields[col[c]] + "'", source,
              number, kColumns[c]);
    }
    if (!out.t.empty()) {
      Require(v[0] > out.t.back(),
              util::Format("stamps must increase: %.9f s after %.9f s on line %d", v[0],
                           out.t.back(), out.lines.back()),
              source, number, "t");
    }
    const Eigen::Quaterniond q(v[4], v[5], v[6], v[7]);
    Require(std::abs(q.norm() - 1.0) <= kUnitTolerance,
            util::Format("expected a unit quaternion qw,qx,qy,qz (norm %.6g)", q.norm()), source,
            number, "qw");
    out.t.push_back(v[0]);
    out.positions.emplace_back(v[1], v[2], v[3]);
    out.orientations.push_back(q.normalized());
    out.lines.push_back(number);
  }
  Require(out.t.size() >= 2,
          "expected a header t,x,y,z,qw,qx,qy,qz and at least two rows (the tool trajectory)",
          source);
  return out;
}

Trajectory ReadTrajectoryCsv(const std::string& path) {
  return ParseTrajectoryCsv(ReadFile(path), path);
}

std::string TrajectoryToCsv(const Trajectory& tr) {
  std::string out = "t,x,y,z,qw,qx,qy,qz\n";
  for (size_t k = 0; k < tr.t.size(); ++k) {
    const Eigen::Vector3d& p = tr.positions[k];
    const Eigen::Quaterniond& q = tr.orientations[k];
    out += util::Format("%.9f,%.12f,%.12f,%.12f,%.12f,%.12f,%.12f,%.12f\n", tr.t[k], p.x(), p.y(),
                        p.z(), q.w(), q.x(), q.y(), q.z());
  }
  return out;
}

}  // namespace vergence::io
