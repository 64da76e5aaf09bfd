// Point lists (CSV): a header naming columns x, y, z (planar lists may give x, z only),
// then one point per row; other columns are ignored, '#' lines and blank lines skipped
// (docs/formats.md, "Region points CSV").
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vergence::io {

// Parses the CSV text; `source` names the file in messages. Throws InputError naming the
// file, line and column.
std::vector<Eigen::Vector3d> ParsePointsCsv(const std::string& text, const std::string& source,
                                            bool planar);
// Reads and parses a file.
std::vector<Eigen::Vector3d> ReadPointsCsv(const std::string& path, bool planar);

}  // namespace vergence::io
