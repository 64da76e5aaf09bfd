#include "vergence/io/motions_csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "testing/input_error.h"
#include "vergence/util/error.h"

namespace vergence::io {
namespace {

std::string Parse(const std::string& text) {
  return testing::InputErrorMessage([&] { ParseMotions(text, "log.csv"); });
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(MotionsCsv, ParsesTheFormatsExample) {
  const MotionLog log = ParseMotions(
      "t,x,y,z,u1,v1,u2,v2\n"
      "0.0000,-0.058831,-0.013182,0.251092,290.071,248.969,326.559,242.911\n"
      "0.0541,0.012839,0.118920,0.320239,436.244,,453.607,177.503\n",
      "log.csv");
  ASSERT_EQ(log.samples.size(), 2u);
  EXPECT_EQ(log.num_cameras, 2);
  EXPECT_FALSE(log.has_orientations);
  EXPECT_DOUBLE_EQ(log.samples[0].position.z(), 0.251092);
  ASSERT_TRUE(log.samples[0].pixels[1].has_value());
  EXPECT_DOUBLE_EQ((*log.samples[0].pixels[1])[0], 326.559);
  EXPECT_FALSE(log.samples[1].pixels[0].has_value());  // v1 empty: not tracked
  EXPECT_TRUE(log.samples[1].pixels[1].has_value());
  EXPECT_DOUBLE_EQ(log.samples[1].t, 0.0541);
  EXPECT_EQ(log.samples[1].line, 3);
}

TEST(MotionsCsv, AcceptsByteOrderMarkCrlfSpacesAndTrailingBlankLines) {
  const MotionLog log = ParseMotions(
      "\xEF\xBB\xBF t , x,y ,z,u1,v1,u2,v2\r\n"
      "0, +0.5,1e-3,0.25,290,248,326,242\r\n"
      "0.05,0.1,0.2,0.3,291,249,327,243\r\n\r\n\r\n",
      "log.csv");
  ASSERT_EQ(log.samples.size(), 2u);
  EXPECT_DOUBLE_EQ(log.samples[0].position.x(), 0.5);
  EXPECT_DOUBLE_EQ(log.samples[0].position.y(), 1e-3);
  EXPECT_EQ(log.samples[1].line, 3);
}

TEST(MotionsCsv, ColumnOrderIsFreeCommentsAndExtrasIgnored) {
  const MotionLog log = ParseMotions(
      "# a comment before the header\n"
      "v1,u1,note,z,y,x,qx,qy,qz,qw,t\n"
      "  # and one between rows\n"
      "20,10,hello,3,2,1,0,0,0,1,0.5\n"
      "nan,nan,,3,2,1,1,0,0,0,0.6\r\n",
      "log.csv");
  ASSERT_EQ(log.samples.size(), 2u);
  EXPECT_EQ(log.num_cameras, 1);
  EXPECT_TRUE(log.has_orientations);
  EXPECT_EQ(log.samples[0].position, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(*log.samples[0].pixels[0], Eigen::Vector2d(10, 20));
  EXPECT_FALSE(log.samples[1].pixels[0].has_value());
  EXPECT_DOUBLE_EQ(log.samples[1].orientation.x(), 1.0);
  EXPECT_EQ(log.samples[1].line, 5);
}

TEST(MotionsCsv, RoundTripsThroughTheWriter) {
  MotionLog log;
  log.num_cameras = 3;
  log.has_orientations = true;
  for (int k = 0; k < 4; ++k) {
    MotionSample s;
    s.t = 0.05 * k;
    s.position = Eigen::Vector3d(0.1 * k, -0.123456789, 0.25);
    s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d(0, 0.6, 0.8)));
    s.pixels = {Eigen::Vector2d(100.25 + k, 200.5), std::nullopt,
                Eigen::Vector2d(-3.125, 479.0625)};
    log.samples.push_back(s);
  }
  const MotionLog back = ParseMotions(MotionsToCsv(log, {"made by a test"}), "rt.csv");
  ASSERT_EQ(back.samples.size(), log.samples.size());
  EXPECT_EQ(back.num_cameras, 3);
  EXPECT_TRUE(back.has_orientations);
  for (size_t k = 0; k < log.samples.size(); ++k) {
    EXPECT_NEAR((back.samples[k].position - log.samples[k].position).norm(), 0, 1e-9);
    EXPECT_NEAR(back.samples[k].orientation.angularDistance(log.samples[k].orientation), 0, 1e-8);
    EXPECT_FALSE(back.samples[k].pixels[1].has_value());
    EXPECT_EQ(*back.samples[k].pixels[2], *log.samples[k].pixels[2]);
    EXPECT_EQ(back.samples[k].line, static_cast<int>(k) + 3);
  }
}

TEST(MotionsCsv, MissingRequiredColumn) {
  const std::string m = Parse("t,x,y,u1,v1\n0,1,2,3,4\n");
  EXPECT_TRUE(Contains(m, "log.csv:1:")) << m;
  EXPECT_TRUE(Contains(m, "missing required column 'z'")) << m;
  EXPECT_TRUE(Contains(Parse("t,x,y,z,u1,v1,u3,v3\n0,1,2,3,4,5,6,7\n"), "'u2'"));
  EXPECT_TRUE(Contains(Parse("t,x,y,z,u1\n0,1,2,3,4\n"), "missing required column 'v1'"));
  EXPECT_TRUE(Contains(Parse("t,x,y,z\n0,1,2,3\n"), "missing required column 'u1'"));
  EXPECT_TRUE(Contains(Parse("t,x,y,z,u1,v1,qw,qx\n0,1,2,3,4,5,1,0\n"), "missing qy, qz"));
  // A plan (no observations) needs no pixel columns.
  MotionReadOptions plan;
  plan.require_pixels = false;
  EXPECT_EQ(ParseMotions("x,y,z\n1,2,3\n", "plan.csv", plan).num_cameras, 0);
}

TEST(MotionsCsv, TextInANumberFieldNamesLineAndColumn) {
  const std::string m = Parse("t,x,y,z,u1,v1\n0,1,2,3,4,5\n0.1,1,abc,3,4,5\n");
  EXPECT_TRUE(Contains(m, "log.csv:3:7: column 'y' (field 3): expected a number, got 'abc'")) << m;
  const std::string p = Parse("t,x,y,z,u1,v1\n0,1,2,3,4,oops\n");
  EXPECT_TRUE(Contains(p, "log.csv:2:11: column 'v1'")) << p;
  EXPECT_TRUE(Contains(Parse("t,x,y,z,u1,v1\n0,1,,3,4,5\n"),
                       "column 'y' (field 3): expected a "
                       "number, the field is empty"));
}

TEST(MotionsCsv, NonFiniteValues) {
  EXPECT_TRUE(Contains(Parse("t,x,y,z,u1,v1\n0,1,2,inf,4,5\n"), "log.csv:2:7: column 'z'"));
  EXPECT_TRUE(Contains(Parse("t,x,y,z,u1,v1\n0,nan,2,3,4,5\n"), "column 'x'"));
  EXPECT_TRUE(Contains(Parse("t,x,y,z,u1,v1\n0,1,2,3,-inf,5\n"), "finite pixel coordinate"));
  EXPECT_TRUE(Contains(Parse("t,x,y,z,u1,v1\n0,1,2,3,1e999,5\n"), "column 'u1'"));
}

TEST(MotionsCsv, WrongFieldCount) {
  const std::string m = Parse("t,x,y,z,u1,v1\n0,1,2,3,4,5\n0,1,2,3,4\n");
  EXPECT_TRUE(Contains(m, "log.csv:3:1: expected 6 comma-separated fields")) << m;
  EXPECT_TRUE(Contains(m, "got 5")) << m;
}

TEST(MotionsCsv, DuplicateColumnNames) {
  const std::string m = Parse("t,x,y,z,u1,v1,x\n0,1,2,3,4,5,6\n");
  EXPECT_TRUE(Contains(m, "log.csv:1:15: header field 7: duplicate column name 'x'")) << m;
}

TEST(MotionsCsv, EmptyFileAndNoRows) {
  EXPECT_TRUE(Contains(Parse(""), "log.csv: empty file"));
  EXPECT_TRUE(Contains(Parse("# only a comment\n\n"), "empty file"));
  EXPECT_TRUE(Contains(Parse("t,x,y,z,u1,v1\n"), "no samples"));
}

TEST(MotionsCsv, QuaternionMustBeUnit) {
  const std::string m = Parse("x,y,z,qw,qx,qy,qz,u1,v1\n1,2,3,1,1,0,0,4,5\n");
  EXPECT_TRUE(Contains(m, "log.csv:2:7: column 'qw'")) << m;
  EXPECT_TRUE(Contains(m, "unit norm")) << m;
}

}  // namespace
}  // namespace vergence::io
