// Region point lists (io/points_csv.h): header-named columns, planar x,z lists, and errors
// that name the file, line and column.
#include "vergence/io/points_csv.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "testing/input_error.h"
#include "testing/shell.h"

namespace vergence::io {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "vergence_points_csv_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  testing::Spit(path, text);
  return path;
}

// Files from spreadsheets and other tools: a byte-order mark, CRLF line ends, spaces
// around names and numbers, '+0.5' and '1e-3', trailing blank lines.
TEST(PointsCsv, AcceptsTheUntidyFilesOfOtherTools) {
  const std::string p =
      Write("bom.csv", "\xEF\xBB\xBF x , y ,z\r\n+0.5, 1e-3 ,2\r\n-1,0, 1.5 \r\n\r\n\n");
  const std::vector<Eigen::Vector3d> pts = ReadPointsCsv(p, false);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[0], Eigen::Vector3d(0.5, 1e-3, 2));
  EXPECT_EQ(pts[1], Eigen::Vector3d(-1, 0, 1.5));
  // Line numbers still count every line (the BOM is not a line).
  testing::ExpectInputError(
      [&] { ReadPointsCsv(Write("b2.csv", "\xEF\xBB\xBFx,y,z\r\n\r\n1,2\r\n"), false); },
      "b2.csv:3: expected 3 fields, got 2");
}

TEST(PointsCsv, ReadsColumnsByNameInAnyOrderSkippingCommentsAndBlankLines) {
  const std::string p =
      Write("a.csv", "# region\nlabel,z,x,y\n\nA,0.9,0.1,-0.2\r\n# mid\nB,1.0,0,0.05\n");
  const std::vector<Eigen::Vector3d> pts = ReadPointsCsv(p, false);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[0], Eigen::Vector3d(0.1, -0.2, 0.9));
  EXPECT_EQ(pts[1], Eigen::Vector3d(0, 0.05, 1.0));
}

TEST(PointsCsv, PlanarListsMayLeaveOutY) {
  const std::string p = Write("b.csv", "x,z\n0.5,3\n");
  const std::vector<Eigen::Vector3d> pts = ReadPointsCsv(p, true);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_EQ(pts[0], Eigen::Vector3d(0.5, 0, 3));
  testing::ExpectInputError([&] { ReadPointsCsv(p, false); }, "columns x,y,z");
}

TEST(PointsCsv, ErrorsNameFileLineAndColumn) {
  const std::string bad = Write("c.csv", "x,y,z\n1,2,3\n1,oops,3\n");
  testing::ExpectInputError([&] { ReadPointsCsv(bad, false); }, bad + ":3: field 'y'");
  const std::string short_row = Write("d.csv", "x,y,z\n1,2\n");
  testing::ExpectInputError([&] { ReadPointsCsv(short_row, false); }, short_row + ":2");
  const std::string empty = Write("e.csv", "x,y,z\n");
  testing::ExpectInputError([&] { ReadPointsCsv(empty, false); }, "no points");
  testing::ExpectInputError([&] { ReadPointsCsv(empty + ".missing", false); }, ".missing");
}

}  // namespace
}  // namespace vergence::io
