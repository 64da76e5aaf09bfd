// The parts of import: raw images to PNG (decoded back by OpenCV's own codec, pixel-exact),
// grouping by stamp, camera names, CameraInfo to a rig camera, exact seconds, and whole
// imports of small image folders (dropping by gap and range, counts, nothing left on failure),
// and recordings written as import folders without a container.
#include "vergence/recording/import.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "testing/input_error.h"
#include "vergence/io/motions_csv.h"
#include "vergence/recording/image_folder.h"
#include "vergence/recording/image_out.h"
#include "vergence/recording/import_folder.h"
#include "vergence/util/atomic_file.h"

namespace vergence::recording {
namespace {
namespace fs = std::filesystem;
using vergence::testing::ExpectInputError;

cv::Mat Decode(const std::vector<std::uint8_t>& png) {
  return cv::imdecode(
      cv::Mat(1, static_cast<int>(png.size()), CV_8U, const_cast<std::uint8_t*>(png.data())),
      cv::IMREAD_UNCHANGED);
}

// A raw image message of `m`'s pixels (`m` in the message's channel order), rows padded to
// `step`, 16-bit samples big- or little-endian.
struct RawImage {
  std::string bytes;
  Image image;
};
RawImage Raw(const cv::Mat& m, const std::string& encoding, size_t pad, bool big_endian) {
  RawImage r;
  const size_t row = m.cols * m.elemSize();
  const size_t step = row + pad;
  r.bytes.assign(step * m.rows, '\x5a');  // padding bytes that must not show up
  for (int y = 0; y < m.rows; ++y) {
    std::memcpy(r.bytes.data() + y * step, m.ptr(y), row);
    if (m.elemSize1() == 2) {
      const std::uint16_t one = 1;
      const bool host_little = *reinterpret_cast<const std::uint8_t*>(&one) == 1;
      if (big_endian == host_little) {
        for (size_t i = 0; i < row; i += 2)
          std::swap(r.bytes[y * step + i], r.bytes[y * step + i + 1]);
      }
    }
  }
  r.image.width = m.cols;
  r.image.height = m.rows;
  r.image.encoding = encoding;
  r.image.big_endian = big_endian;
  r.image.step = static_cast<std::uint32_t>(step);
  r.image.data = r.bytes;
  return r;
}

cv::Mat Random(int type, int seed) {
  cv::Mat m(7, 9, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_8U ? 256 : 65536);
  return m;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(RawImageToPng, EveryEncodingDecodesBackPixelExact) {
  struct Case {
    const char* encoding;
    int type;
    int to_bgr;  // the conversion from the message's order to what imdecode returns (BGR[A])
  };
  const Case cases[] = {{"mono8", CV_8UC1, -1},
                        {"8UC1", CV_8UC1, -1},
                        {"mono16", CV_16UC1, -1},
                        {"16UC1", CV_16UC1, -1},
                        {"rgb8", CV_8UC3, cv::COLOR_RGB2BGR},
                        {"bgr8", CV_8UC3, -1},
                        {"rgba8", CV_8UC4, cv::COLOR_RGBA2BGRA},
                        {"bgra8", CV_8UC4, -1},
                        {"rgb16", CV_16UC3, cv::COLOR_RGB2BGR},
                        {"bgr16", CV_16UC3, -1},
                        {"rgba16", CV_16UC4, cv::COLOR_RGBA2BGRA},
                        {"bgra16", CV_16UC4, -1}};
  int seed = 1;
  for (const Case& c : cases) {
    for (size_t pad : {size_t{0}, size_t{5}}) {
      for (bool big : {false, true}) {
        const cv::Mat m = Random(c.type, seed++);
        const RawImage raw = Raw(m, c.encoding, pad, big);
        const cv::Mat back = Decode(RawImageToPng(raw.image, "test"));
        cv::Mat expected = m;
        if (c.to_bgr >= 0) cv::cvtColor(m, expected, c.to_bgr);
        EXPECT_TRUE(Same(back, expected)) << c.encoding << " pad " << pad << " big " << big;
        if (CV_MAT_DEPTH(c.type) == CV_16U) EXPECT_EQ(back.depth(), CV_16U) << c.encoding;
      }
    }
  }
}

TEST(RawImageToPng, DebayersLikeCvtColorAndPutsEachColourWhereThePatternSays) {
  struct Case {
    const char* encoding;
    int code;
    const char* rows;  // the 2x2 pattern, row by row
  };
  const Case cases[] = {{"bayer_rggb8", cv::COLOR_BayerBG2RGB, "RGGB"},
                        {"bayer_bggr8", cv::COLOR_BayerRG2RGB, "BGGR"},
                        {"bayer_gbrg8", cv::COLOR_BayerGR2RGB, "GBRG"},
                        {"bayer_grbg8", cv::COLOR_BayerGB2RGB, "GRBG"},
                        {"bayer_rggb16", cv::COLOR_BayerBG2RGB, "RGGB"},
                        {"bayer_grbg16", cv::COLOR_BayerGB2RGB, "GRBG"}};
  for (const Case& c : cases) {
    const bool wide = std::string(c.encoding).back() == '6';
    const int type = wide ? CV_16UC1 : CV_8UC1;
    // Against cvtColor on random mosaics (with padding, big-endian 16 bits).
    const cv::Mat m = Random(type, 99);
    const cv::Mat back = Decode(RawImageToPng(Raw(m, c.encoding, 3, true).image, "test"));
    cv::Mat rgb, bgr;
    cv::cvtColor(m, rgb, c.code);
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    EXPECT_TRUE(Same(back, bgr)) << c.encoding;
    // A flat scene of R = 200, G = 100, B = 30 (x 256 at 16 bits) through the pattern must
    // come out as that colour away from the border: the pattern's mapping is right.
    cv::Mat mosaic(8, 8, type);
    const int scale = wide ? 256 : 1;
    for (int y = 0; y < 8; ++y) {
      for (int x = 0; x < 8; ++x) {
        const char ch = c.rows[(y % 2) * 2 + x % 2];
        const int v = (ch == 'R' ? 200 : ch == 'G' ? 100 : 30) * scale;
        if (wide) {
          mosaic.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(v);
        } else {
          mosaic.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(v);
        }
      }
    }
    const cv::Mat flat = Decode(RawImageToPng(Raw(mosaic, c.encoding, 0, false).image, "t"));
    cv::Mat f;
    flat.convertTo(f, CV_64F, 1.0 / scale);
    const cv::Vec3d px = f.at<cv::Vec3d>(4, 4);  // B, G, R
    EXPECT_NEAR(px[2], 200, 1) << c.encoding;
    EXPECT_NEAR(px[1], 100, 1) << c.encoding;
    EXPECT_NEAR(px[0], 30, 1) << c.encoding;
  }
}

TEST(RawImageToPng, RefusesUnknownEncodingsShortStepsAndShortData) {
  const cv::Mat m = Random(CV_8UC3, 3);
  RawImage raw = Raw(m, "rgb8", 0, false);
  raw.image.encoding = "rbg8";
  ExpectInputError([&] { RawImageToPng(raw.image, "rec.mcap: topic '/cam'"); },
                   "rec.mcap: topic '/cam': unknown image encoding 'rbg8'");
  ExpectInputError([&] { RawImageToPng(raw.image, "x"); }, "did you mean 'rgb8'");
  raw.image.encoding = "rgb8";
  raw.image.step = 9 * 3 - 1;
  ExpectInputError([&] { RawImageToPng(raw.image, "x"); }, "step 26 is shorter than a row");
  raw.image.step = 9 * 3;
  raw.image.data = raw.image.data.substr(0, raw.image.data.size() - 1);
  ExpectInputError([&] { RawImageToPng(raw.image, "x"); }, "expected at least 189 bytes");
}

TEST(CompressedImageExtension, ComesFromTheBytes) {
  CompressedImage c;
  c.format = "jpeg";
  const std::string png("\x89PNG\r\n\x1a\n....", 12);
  c.data = png;
  EXPECT_EQ(CompressedImageExtension(c, "x"), "png");
  const std::string jpg("\xFF\xD8\xFF\xE0", 4);
  c.data = jpg;
  EXPECT_EQ(CompressedImageExtension(c, "x"), "jpg");
  c.data = "GIF89a";
  ExpectInputError([&] { CompressedImageExtension(c, "x"); }, "format 'jpeg'");
}

TEST(GroupByStamp, GroupsCamerasWithinTheToleranceOneImageOfEachPerRow) {
  // Cameras 0 and 1 triggered together (1 ms apart), camera 2 on its own clock.
  const std::vector<int> cam = {0, 1, 0, 1, 2, 0, 0};
  const std::vector<std::int64_t> t = {0,        1000000,   100000000, 100500000,
                                       50000000, 200000000, 200000001};
  const auto rows = GroupByStamp(cam, t, 50000000 / 2);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0], (std::vector<int>{0, 1}));
  EXPECT_EQ(rows[1], (std::vector<int>{4}));
  EXPECT_EQ(rows[2], (std::vector<int>{2, 3}));
  EXPECT_EQ(rows[3], (std::vector<int>{5}));
  EXPECT_EQ(rows[4], (std::vector<int>{6}));  // same camera: a row of its own
  EXPECT_EQ(GroupByStamp(cam, t, 0).size(), 7u);
  // Exactly half a period apart is not "closer than": two rows.
  EXPECT_EQ(GroupByStamp({0, 1}, {0, 25000000}, 25000000).size(), 2u);
  EXPECT_EQ(GroupByStamp({0, 1}, {0, 24999999}, 25000000).size(), 1u);
}

TEST(Import, CameraNamesAndSpecs) {
  EXPECT_EQ(CameraNameForTopic("/left/image_raw"), "left");
  EXPECT_EQ(CameraNameForTopic("/stereo/left/image"), "stereo_left");
  EXPECT_EQ(CameraNameForTopic("/image"), "image");
  EXPECT_EQ(InfoTopicBeside("/left/image_raw"), "/left/camera_info");
  const CameraSpec s = ParseCameraSpec("left=/l/image,/l/info");
  EXPECT_EQ(s.name, "left");
  EXPECT_EQ(s.image_topic, "/l/image");
  EXPECT_EQ(s.info_topic, "/l/info");
  EXPECT_EQ(ParseCameraSpec("r=/r/image").info_topic, "");
  ExpectInputError([] { ParseCameraSpec("/l/image"); }, "camera: expected NAME=IMAGE_TOPIC");
  ExpectInputError([] { ParseCameraSpec("a/b=/l/image"); }, "no '/'");
}

TEST(Import, CameraInfoToRigCamera) {
  CameraInfo info;
  info.width = 640;
  info.height = 480;
  info.distortion_model = "plumb_bob";
  info.d = {0.1, -0.2, 0.001, 0.002, 0.05};
  info.k = {600, 0, 320, 0, 601, 240, 0, 0, 1};
  const nlohmann::json cam = CameraInfoToRigCamera(info, "left", "x");
  EXPECT_EQ(cam["K"][1][1], 601);
  EXPECT_EQ(cam["distortion"].size(), 5u);
  EXPECT_EQ(cam["image_size"][0], 640);
  info.distortion_model = "rational_polynomial";
  info.d = {0.1, -0.2, 0.001, 0.002, 0.05, 0.01, 0.02, 0.03};
  EXPECT_EQ(CameraInfoToRigCamera(info, "left", "x")["distortion"].size(), 8u);
  info.distortion_model = "equidistant";
  info.d = {0.1, 0.2, 0.3, 0.4};
  ExpectInputError([&] { CameraInfoToRigCamera(info, "left", "x"); },
                   "camera 'left': distortion model 'equidistant' is not supported");
  info.distortion_model = "plumb_bob";
  info.d = {0, 0, 0, 0, 0};
  info.k = {};
  ExpectInputError([&] { CameraInfoToRigCamera(info, "left", "x"); }, "fx, fy > 0");
}

TEST(ImageFolder, SecondsAreReadExactlyToTheNanosecond) {
  std::int64_t ns = 0;
  ASSERT_TRUE(ParseSecondsToNs("1700000000.123456789", &ns));
  EXPECT_EQ(ns, 1700000000123456789LL);
  ASSERT_TRUE(ParseSecondsToNs("-0.5", &ns));
  EXPECT_EQ(ns, -500000000LL);
  ASSERT_TRUE(ParseSecondsToNs("12", &ns));
  EXPECT_EQ(ns, 12000000000LL);
  ASSERT_TRUE(ParseSecondsToNs("0.0000000016", &ns));
  EXPECT_EQ(ns, 2);
  ASSERT_TRUE(ParseSecondsToNs("1.5e3", &ns));
  EXPECT_EQ(ns, 1500000000000LL);
  for (const char* bad : {"", ".", "1.2.3", "abc", "1e99", "99999999999", "1,5"}) {
    EXPECT_FALSE(ParseSecondsToNs(bad, &ns)) << bad;
  }
}

TEST(ImageFolder, PosesCsvErrorsNameTheLineAndColumn) {
  const std::string h = "t,x,y,z,qw,qx,qy,qz\n";
  ExpectInputError([&] { ParseFolderPoses(h + "0,1,2,3,1,0,0,0\n1,1,2,abc,1,0,0,0\n", "p.csv"); },
                   "p.csv:3:7: column 'z': expected a number, got 'abc'");
  ExpectInputError([&] { ParseFolderPoses(h + "0,1,2,3,2,0,0,0\n", "p.csv"); },
                   "p.csv:2:9: column 'qw': expected a unit quaternion");
  ExpectInputError([&] { ParseFolderPoses(h + "1,1,2,3,1,0,0,0\n0.5,1,2,3,1,0,0,0\n", "p.csv"); },
                   "p.csv:3:1: column 't': stamps go backwards");
  ExpectInputError([&] { ParseFolderPoses("t,x,y,z,qw,qx,qy\n", "p.csv"); },
                   "missing required column 'qz'");
  ExpectInputError([&] { ParseFolderPoses(h, "p.csv"); }, "no poses");
  const auto p = ParseFolderPoses("idx,t,x,y,z,qx,qy,qz,qw\n0,1.25,1,2,3,0,0,0,1\n", "p.csv");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].t_ns, 1250000000LL);
  EXPECT_EQ(p[0].pose.translation.z(), 3);
}

TEST(ImageFolder, ImagesCsvFilesAreRelativeToTheFolder) {
  const std::string h = "t,camera,file\n";
  ExpectInputError([&] { ParseFolderImages(h + "0,a,a/1.png\n1,a,/a.jpg\n", "i.csv", "IN"); },
                   "i.csv:3:5: column 'file': expected a file relative to the folder, got the "
                   "absolute path '/a.jpg'");
  const auto im = ParseFolderImages(h + "0,a,a/1.png\n", "i.csv", "IN");
  ASSERT_EQ(im.size(), 1u);
  EXPECT_EQ(im[0].path, "IN/a/1.png");
}

// A folder recording: poses at 10 Hz from 100 s, camera "a" at 20 Hz and camera "b" at 20 Hz
// offset 1 ms (grouped with a), camera "a" also one image before the poses and one in a hole.
class ImportFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("vergence_import_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "in" / "a");
    fs::create_directories(root_ / "in" / "b");
  }
  void TearDown() override { fs::remove_all(root_); }
  void Write(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }
  void Image(const std::string& cam, std::int64_t ns) {
    cv::Mat m(4, 4, CV_8UC1, cv::Scalar(static_cast<int>(ns / 1000000 % 256)));
    std::vector<std::uint8_t> png;
    cv::imencode(".png", m, png);
    Write(root_ / "in" / cam / (std::to_string(ns) + ".png"), std::string(png.begin(), png.end()));
  }
  std::string In() const { return (root_ / "in").string(); }
  std::string Out() const { return (root_ / "out").string(); }
  int Entries() const {
    int n = 0;
    for (auto it = fs::directory_iterator(root_); it != fs::directory_iterator(); ++it) ++n;
    return n;
  }
  fs::path root_;
};

constexpr std::int64_t kT0 = 100000000000LL;  // 100 s

TEST_F(ImportFolder, PosesAtImageStampsGroupingDroppingAndCounts) {
  std::string poses = "t,x,y,z,qw,qx,qy,qz\n";
  for (int k = 0; k <= 10; ++k) {
    if (k == 6 || k == 7) continue;  // a 0.3 s hole between 0.5 and 0.8 s
    const double s = 100 + 0.1 * k;
    char line[128];
    std::snprintf(line, sizeof line, "%.1f,%d,0,0,1,0,0,0\n", s, k);
    poses += line;
  }
  Write(root_ / "in" / "poses.csv", poses);
  Image("a", kT0 - 10000000);  // before the robot data
  for (int k = 0; k <= 20; ++k) {
    Image("a", kT0 + k * 50000000LL);
    Image("b", kT0 + k * 50000000LL + 1000000);
  }
  ImportOptions o;
  o.max_tf_gap = 0.1;
  const ImportSummary s = ImportRecording(In(), Out(), o);
  // In the hole (0.5 .. 0.8 s) a at 0.55 .. 0.75 and b at 0.501 .. 0.751 are further than
  // 0.1 s from one side; a at 0.5 and 0.8 are at samples; b elsewhere at most 0.099 s away.
  const nlohmann::json& r = s.report;
  EXPECT_EQ(r["cameras"][0]["name"], "a");
  EXPECT_EQ(r["cameras"][0]["images_read"], 22);
  EXPECT_EQ(r["cameras"][0]["dropped"]["outside_robot_data"], 1);
  EXPECT_EQ(r["cameras"][0]["dropped"]["beyond_max_tf_gap"], 5);
  EXPECT_EQ(r["cameras"][1]["dropped"]["beyond_max_tf_gap"], 6);
  // b's last image (1.001 s) is after the last pose (1.0 s).
  EXPECT_EQ(r["cameras"][1]["dropped"]["outside_robot_data"], 1);
  EXPECT_EQ(s.images_kept, 16 + 14);
  EXPECT_EQ(s.images_dropped, 6 + 7);
  EXPECT_EQ(s.rows, 16);  // a and b 1 ms apart: one row each trigger
  EXPECT_EQ(s.robot_samples, 9);
  EXPECT_NEAR(r["robot"]["largest_gap_s"].get<double>(), 0.3, 1e-12);
  // The poses at the stamps: x = 10 t (linear), at a's stamps exactly.
  const std::string motions = ReadFile(Out() + "/motions.csv");
  EXPECT_NE(motions.find("\n0.000000000,0,0,0,1,0,0,0,,,,\n"), std::string::npos) << motions;
  EXPECT_NE(motions.find("\n0.050000000,0.5,0,0,1,0,0,0,,,,\n"), std::string::npos) << motions;
  const std::string images = ReadFile(Out() + "/images.csv");
  EXPECT_NE(images.find("\n1,b,0.051000000,images/b/000001.png\n"), std::string::npos) << images;
  EXPECT_TRUE(fs::is_regular_file(Out() + "/images/b/000001.png"));
  EXPECT_FALSE(fs::exists(Out() + "/intrinsics.json"));  // no CameraInfo in a folder
  // every and the window.
  o.every = 2;
  o.start = 0.3;
  const ImportSummary w = ImportRecording(In(), Out(), o);  // replaces the previous import
  // The window counts from the earliest stamp (a's 99.99 s): 0.3 s later is 100.29 s, so
  // a's 99.99 .. 100.25 (7 images) are before it; of the 15 left, every second is skipped.
  EXPECT_EQ(w.report["cameras"][0]["dropped"]["outside_window"], 7);
  EXPECT_EQ(w.report["cameras"][0]["dropped"]["every"], 7);
  EXPECT_EQ(Entries(), 2);  // in, out: no temporary folder left
  // "out/" names the same folder (its temporary sibling is beside it, not inside).
  ImportRecording(In(), Out() + "/", o);
  EXPECT_EQ(Entries(), 2);
  EXPECT_TRUE(fs::is_regular_file(Out() + "/import.json"));
  EXPECT_EQ(std::distance(fs::directory_iterator(Out()), fs::directory_iterator()), 5);
}

// A clock offset written back into an import's document: the cameras named by position get it
// (σ null for a given offset), every other field stays; not an import, or a camera it does not
// have, is refused.
TEST_F(ImportFolder, ClockOffsetWrittenBackIntoTheCamerasNamed) {
  std::string poses = "t,x,y,z,qw,qx,qy,qz\n";
  for (int k = 0; k <= 6; ++k) poses += "100." + std::to_string(k) + ",0,0,0,1,0,0,0\n";
  Write(root_ / "in" / "poses.csv", poses);
  for (int k = 0; k < 5; ++k) {
    Image("a", kT0 + 100000000LL * (k + 1));
    Image("b", kT0 + 100000000LL * (k + 1));
  }
  ImportRecording(In(), Out(), {});
  const std::string path = Out() + "/import.json", text = ReadFile(path);
  const nlohmann::json original = nlohmann::json::parse(text);
  nlohmann::json back = ImportWithTimeOffset(text, path, {1}, -0.012, 0.0004, "estimate", "r.json");
  EXPECT_FALSE(back["cameras"][0].contains("time_offset"));
  EXPECT_EQ(
      back["cameras"][1]["time_offset"],
      nlohmann::json({{"s", -0.012}, {"std_s", 0.0004}, {"mode", "estimate"}, {"rig", "r.json"}}));
  back["cameras"][1].erase("time_offset");
  EXPECT_EQ(back, original);
  // Again over the written document: replaced, and null σ for a fixed offset.
  const nlohmann::json again =
      ImportWithTimeOffset(back.dump(), path, {0, 1}, 0.02, NAN, "fixed", "s.json");
  for (int c : {0, 1}) {
    EXPECT_EQ(again["cameras"][c]["time_offset"]["s"], 0.02);
    EXPECT_TRUE(again["cameras"][c]["time_offset"]["std_s"].is_null());
  }
  ExpectInputError([&] { ImportWithTimeOffset(text, path, {2}, 0, 0, "estimate", "r"); },
                   "camera 3 is not one of the 2 cameras");
  ExpectInputError(
      [&] { ImportWithTimeOffset("{\"format\": \"x\"}", path, {0}, 0, 0, "fixed", "r"); },
      "vergence.import/1");
  ExpectInputError([&] { ImportWithTimeOffset("{", path, {0}, 0, 0, "fixed", "r"); }, "not JSON");
}

TEST_F(ImportFolder, FailuresLeaveNothing) {
  Write(root_ / "in" / "poses.csv", "t,x,y,z,qw,qx,qy,qz\n100,0,0,0,1,0,0,0\n101,0,0,0,1,0,0,0\n");
  Image("a", kT0 + 500000000);
  ImportOptions o;
  o.max_tf_gap = 0.05;  // 0.5 s from either side
  ExpectInputError([&] { ImportRecording(In(), Out(), o); }, "no image could be posed");
  EXPECT_EQ(Entries(), 1);
  o.cameras = {{"left", "c", ""}};
  ExpectInputError([&] { ImportRecording(In(), Out(), o); }, "no camera 'c' in the folder");
  EXPECT_EQ(Entries(), 1);
  // A non-empty folder that is not an import is not replaced.
  fs::create_directories(Out());
  Write(Out() + "/keep.txt", "x");
  o.cameras.clear();
  o.max_tf_gap = 1;
  ExpectInputError([&] { ImportRecording(In(), Out(), o); }, "neither empty nor a previous import");
  EXPECT_TRUE(fs::exists(Out() + "/keep.txt"));
  EXPECT_EQ(Entries(), 2);
}

// A recording made without a container, written by the one writer of import folders: the
// poses read back by the motion-log reader, every image listed with its row and camera,
// import.json's counts; stamps that do not increase are refused with nothing left, and a
// previous import is replaced.
TEST_F(ImportFolder, AFolderRecordingIsAnImport) {
  FolderRecording rec;
  rec.input = "board.json";
  rec.kind = "simulate-log";
  rec.source = "simulated";
  rec.robot_source = "simulate-log";
  rec.cameras = {"left", "right"};
  rec.intrinsics = nlohmann::json::array({{{"name", "left"}}, {{"name", "right"}}});
  for (int k = 0; k < 3; ++k) {
    RigidPose p;
    p.translation = Eigen::Vector3d(0.1 * k, -0.2, 0.05 * k);
    p.rotation =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d(1, 2, 3).normalized()));
    rec.rows.push_back({kT0 + 54000000LL * k, p});
  }
  // No image of the right camera in row 1.
  auto image = [](int row, int camera, std::string* ext) {
    *ext = "png";
    return row == 1 && camera == 1 ? std::vector<std::uint8_t>()
                                   : std::vector<std::uint8_t>(8, static_cast<std::uint8_t>(row));
  };
  const nlohmann::json report = WriteFolderRecording(Out(), rec, image);
  EXPECT_EQ(report["rows"], 3);
  EXPECT_EQ(report["images_kept"], 5);
  EXPECT_EQ(report["cameras"][1]["name"], "right");
  EXPECT_EQ(report["cameras"][1]["images_kept"], 2);
  EXPECT_EQ(nlohmann::json::parse(ReadFile(Out() + "/import.json")), report);
  io::MotionReadOptions ro;
  ro.require_pixels = false;
  const io::MotionLog log = io::ReadMotions(Out() + "/motions.csv", ro);
  ASSERT_EQ(log.samples.size(), 3u);
  EXPECT_EQ(log.num_cameras, 2);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(log.samples[k].t, 0.054 * k, 1e-12);
    EXPECT_LT((log.samples[k].position - rec.rows[k].pose.translation).norm(), 1e-11);
    EXPECT_LT(log.samples[k].orientation.angularDistance(rec.rows[k].pose.rotation), 1e-11);
  }
  EXPECT_EQ(ReadFile(Out() + "/images.csv"),
            "row,camera,t,file\n"
            "0,left,0.000000000,images/left/000000.png\n"
            "0,right,0.000000000,images/right/000000.png\n"
            "1,left,0.054000000,images/left/000001.png\n"
            "2,left,0.108000000,images/left/000002.png\n"
            "2,right,0.108000000,images/right/000002.png\n");
  EXPECT_EQ(ReadFile(Out() + "/images/right/000002.png"), std::string(8, '\x02'));
  EXPECT_FALSE(fs::exists(Out() + "/images/right/000001.png"));
  EXPECT_TRUE(fs::exists(Out() + "/intrinsics.json"));
  EXPECT_TRUE(fs::exists(Out() + "/robot.csv"));
  // Stamps that go backwards: refused, the previous import kept, nothing beside it.
  FolderRecording back = rec;
  back.rows[2].t_ns = back.rows[1].t_ns;
  ExpectInputError([&] { WriteFolderRecording(Out(), back, image); }, "stamps must increase");
  EXPECT_EQ(Entries(), 2);  // in/ and out/
  EXPECT_TRUE(fs::exists(Out() + "/images/left/000002.png"));
  // Cameras named twice, or with a name that is not a folder's: refused, nothing written.
  for (const std::vector<std::string>& names :
       {std::vector<std::string>{"left", "left"}, std::vector<std::string>{"left", "a/b"}}) {
    FolderRecording bad = rec;
    bad.cameras = names;
    ExpectInputError([&] { WriteFolderRecording(Out(), bad, image); }, "cameras: ");
    EXPECT_TRUE(fs::exists(Out() + "/images/right/000002.png"));
    EXPECT_EQ(Entries(), 2);
  }
  // A previous import is replaced whole.
  rec.rows.resize(1);
  rec.intrinsics = nullptr;
  EXPECT_EQ(WriteFolderRecording(Out(), rec, image)["rows"], 1);
  EXPECT_FALSE(fs::exists(Out() + "/images/left/000002.png"));
  EXPECT_FALSE(fs::exists(Out() + "/intrinsics.json"));
  EXPECT_EQ(Entries(), 2);
}

}  // namespace
}  // namespace vergence::recording
