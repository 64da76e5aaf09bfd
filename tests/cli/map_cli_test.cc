// End to end: the maps' visible and reason columns (--image-margin) and the accuracy-map
// command, through the real binary: counts in the JSON equal a direct count of the CSV, bad
// options exit 2 naming the option and leave no file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.h"

namespace {

namespace fs = std::filesystem;
using vergence::testing::Result;
using vergence::testing::Slurp;

class MapCli : public vergence::testing::CliTest {};

// The paper rig looks along -x from x = 0.9 m: the plane y = 0 from behind the cameras to
// well beyond the target reaches outside both images.
const std::string kPlane = " --plane xz --at 0 --x=-0.8:1.2:41 --z=-0.5:0.5:21";

TEST_F(MapCli, VisibleAndReasonColumnsMatchTheSummary) {
  for (const char* margin : {"0", "60"}) {
    const Result r = Run("stability-map rig --estimate " + Rig() + " --perturb inward=3" + kPlane +
                         " --model sampled --image-margin " + margin + " --csv " + Out("m.csv") +
                         " --json " + Out("m.json"));
    ASSERT_EQ(r.code, 0) << r.err;
    auto cols = vergence::testing::CsvColumns(Slurp(Out("m.csv")));
    const auto j = nlohmann::json::parse(Slurp(Out("m.json")));
    const size_t n = cols["x"].size();
    ASSERT_EQ(n, 41u * 21u);
    int64_t visible = 0, stable_visible = 0, disc_visible = 0;
    std::map<std::string, int64_t> reasons;
    for (size_t i = 0; i < n; ++i) {
      const bool vis = cols["visible"][i] == "1";
      visible += vis;
      stable_visible += vis && cols["stable"][i] == "1";
      disc_visible += vis && cols["disc_stable"][i] == "1";
      ++reasons[cols["reason"][i]];
      EXPECT_EQ(cols["valid"][i] == "1", cols["reason"][i] == "ok") << i;
    }
    EXPECT_EQ(j["visible_points"], visible) << margin;
    EXPECT_EQ(j["stable_visible_points"], stable_visible);
    EXPECT_DOUBLE_EQ(j["stable_fraction_of_visible"].get<double>(),
                     static_cast<double>(stable_visible) / visible);
    EXPECT_DOUBLE_EQ(j["sampled"]["stable_fraction_of_visible"].get<double>(),
                     static_cast<double>(disc_visible) / visible);
    EXPECT_EQ(j["visibility"]["test"], "image");
    EXPECT_DOUBLE_EQ(j["visibility"]["image_margin_px"].get<double>(), std::stod(margin));
    int64_t total = 0;
    for (const auto& [token, count] : j["reasons"].items()) {
      EXPECT_EQ(count.get<int64_t>(), reasons[token]) << token;
      total += count.get<int64_t>();
    }
    EXPECT_EQ(total, static_cast<int64_t>(n));
    EXPECT_EQ(j["reasons"]["ok"], j["valid_points"]);
    // Not vacuous: points behind the cameras, and valid points that no camera sees.
    EXPECT_GT(reasons["behind_camera"], 0);
    EXPECT_LT(visible, j["valid_points"].get<int64_t>());
    EXPECT_GT(visible, 0);
  }
}

TEST_F(MapCli, BadImageMarginExitsTwoNamingTheOption) {
  const int inputs = CountFiles();
  for (const std::string bad : {"-1", "240", "nan"}) {
    const Result r = Run("stability-map rig --estimate " + Rig() + " --perturb inward=3" + kPlane +
                         " --image-margin " + bad + " --csv " + Out("m.csv"));
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--image-margin"), std::string::npos) << r.err;
    EXPECT_EQ(CountFiles(), inputs);
  }
  const Result point = Run("gain-bounds rig --estimate " + Rig() +
                           " --perturb inward=3 --point 0,0,0 --image-margin 10");
  EXPECT_EQ(point.code, 2) << point.err;
  EXPECT_NE(point.err.find("--image-margin applies to maps"), std::string::npos) << point.err;
}

// --html: a decimated map's page links the full CSV, written beside the page when no --csv
// is given (the same bytes --csv writes); a page into a missing folder exits 2 and leaves no
// file. (The page itself is checked in a browser: tests/html/pages_check.py.)
TEST_F(MapCli, HtmlPageOfALargeMapWritesTheFullCsvBesideIt) {
  const std::string big =
      "stability-map planar --baseline 2 --theta 15,-15 --x=-3:3:300 --z "
      "0.05:6:300 -q";
  const Result r = Run(big + " --html " + Out("big.html"));
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(Run(big + " --csv " + Out("ref.csv")).code, 0);
  EXPECT_EQ(Slurp(Out("big.csv")), Slurp(Out("ref.csv")));
  const std::string page = Slurp(Out("big.html"));
  EXPECT_NE(page.find("\"csv\":\"big.csv\""), std::string::npos);
  EXPECT_NE(page.find("\"decimated\":true"), std::string::npos);
  // Small enough to show whole: no CSV beside it.
  ASSERT_EQ(Run("stability-map planar --baseline 2 --theta 15,-15 --x=-3:3:31 --z 0.05:6:30 "
                "--html " +
                Out("small.html"))
                .code,
            0);
  EXPECT_FALSE(fs::exists(Out("small.csv")));
  const int files = CountFiles();
  const Result bad = Run(big + " --html " + Out("no/such/folder/m.html"));
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_NE(bad.err.find("does not exist"), std::string::npos) << bad.err;
  EXPECT_EQ(CountFiles(), files);
}

TEST_F(MapCli, AccuracyMapWritesCsvJsonPng) {
  const Result r = Run("accuracy-map --estimate " + Rig() + kPlane + " --noise-px 1 -o " +
                       Out("a.csv") + " --json " + Out("a.json") + " --png " + Out("a.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = Slurp(Out("a.csv"));
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "x,y,z,valid,visible,reason,depth_px_mm,lateral_px_mm,depth_cal_mm,lateral_cal_mm,"
            "depth_total_mm,lateral_total_mm,servo_precision_mm");
  auto cols = vergence::testing::CsvColumns(csv);
  const auto j = nlohmann::json::parse(Slurp(Out("a.json")));
  EXPECT_EQ(j["format"], "vergence.accuracy-map/1");
  EXPECT_EQ(j["points"], 41 * 21);
  EXPECT_TRUE(j["covariance"].is_null());
  int64_t valid = 0;
  size_t target = 0;  // the row nearest the origin
  double nearest = 1e9;
  for (size_t i = 0; i < cols["x"].size(); ++i) {
    const double d = std::hypot(std::stod(cols["x"][i]), std::stod(cols["z"][i]));
    if (d < nearest) nearest = d, target = i;
    valid += cols["valid"][i] == "1";
    if (cols["valid"][i] != "1") continue;
    EXPECT_TRUE(cols["depth_cal_mm"][i].empty());  // no covariance
    EXPECT_EQ(cols["depth_total_mm"][i], cols["depth_px_mm"][i]);
  }
  // At the target, 0.9 m from a 0.3 m baseline: a few mm in depth, under a mm across.
  ASSERT_LT(nearest, 1e-9);
  ASSERT_EQ(cols["valid"][target], "1");
  EXPECT_GT(std::stod(cols["depth_px_mm"][target]), 1.0);
  EXPECT_LT(std::stod(cols["depth_px_mm"][target]), 5.0);
  EXPECT_LT(std::stod(cols["lateral_px_mm"][target]), 1.0);
  EXPECT_EQ(j["valid_points"], valid);
  EXPECT_GT(valid, 0);
  EXPECT_LT(valid, 41 * 21);  // points behind the cameras
  EXPECT_GT(fs::file_size(Out("a.png")), 10000u);
}

TEST_F(MapCli, AccuracyMapBadOptionsExitTwo) {
  const int inputs = CountFiles();
  const std::string no_k = Write("no_k.json", R"({"format": "vergence.rig/1", "cameras": [
    {"name": "a", "R": [[1,0,0],[0,1,0],[0,0,1]], "c": [-0.1,0,0]},
    {"name": "b", "R": [[1,0,0],[0,1,0],[0,0,1]], "c": [0.1,0,0]}]})");
  const struct {
    std::string args, expect;
  } cases[] = {
      {"--estimate " + Rig() + kPlane + " --noise-px 0", "--noise-px"},
      {"--estimate " + Rig() + kPlane + " --noise-px=-1", "--noise-px"},
      {"--estimate " + Rig() + " --plane xz --at 0 --x=-1:1:5", "--z"},
      {"--estimate " + Rig() + " --volume --x=-1:1:3 --y=-1:1:3 --z=-1:1:3 --png " + Out("v.png"),
       "--png needs --plane"},
      {"--estimate " + Rig() + kPlane + " --image-margin 400", "--image-margin"},
      {"--estimate " + Rig() + kPlane + " --projection drop9", "--projection"},
      {"--estimate " + Rig() + kPlane + " --covariance " + Out("missing.json"), "missing.json"},
      {"--estimate " + no_k + kPlane, "no K"},
      {kPlane, "--estimate"},
  };
  for (const auto& c : cases) {
    const Result r = Run("accuracy-map " + c.args + " --json " + Out("a.json"));
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\nstderr: " << r.err;
    EXPECT_EQ(CountFiles(), inputs + 1) << "output left behind by: " << c.args;
  }
}

}  // namespace
