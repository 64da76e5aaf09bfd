#include "vergence/io/points_csv.h"

#include "vergence/io/csv.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/grid.h"

namespace vergence::io {

std::vector<Eigen::Vector3d> ParsePointsCsv(const std::string& text, const std::string& spec,
                                            bool planar) {
  std::vector<Eigen::Vector3d> points;
  int header_line = 0;
  std::vector<std::string> header;
  int ix = -1, iy = -1, iz = -1;
  for (const auto& [number, line] : CsvContentLines(text)) {
    std::vector<std::string> fields;
    for (const CsvField& f : SplitCsvLine(line)) fields.push_back(f.text);
    if (header.empty()) {
      header = fields;
      header_line = number;
      for (size_t c = 0; c < header.size(); ++c) {
        if (header[c] == "x") ix = static_cast<int>(c);
        if (header[c] == "y") iy = static_cast<int>(c);
        if (header[c] == "z") iz = static_cast<int>(c);
      }
      Require(ix >= 0 && iz >= 0 && (iy >= 0 || planar),
              "expected a header with columns x,y,z" + std::string(planar ? " (or x,z)" : ""), spec,
              header_line);
      continue;
    }
    Require(fields.size() == header.size(),
            "expected " + std::to_string(header.size()) + " fields, got " +
                std::to_string(fields.size()),
            spec, number);
    auto num = [&, number = number](int c) {
      std::string what = Where(spec, number, header[c]);
      what.resize(what.size() - 2);  // ParseDouble adds ": expected ..."
      return ParseDouble(fields[c], what);
    };
    points.emplace_back(num(ix), iy >= 0 ? num(iy) : 0.0, num(iz));
  }
  Require(!points.empty(), "no points (expected a header x,y,z and at least one row)", spec);
  return points;
}

std::vector<Eigen::Vector3d> ReadPointsCsv(const std::string& path, bool planar) {
  return ParsePointsCsv(ReadFile(path), path, planar);
}

}  // namespace vergence::io
