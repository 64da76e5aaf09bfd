// From a recording to a rig in three commands: the real recording in data/real (20 poses,
// 3 cameras, marker 9) packed into an image folder, an MCAP file (@mcap/core), a rosbag2 .db3
// (Python's sqlite3 with rosbag2's schema) and a ROS 1 bag (python3-rosbag), with the tool
// pose on /tf through an intermediate frame and /tf_static (one edge stored child-to-parent),
// the images as CompressedImage (the JPEG bytes) and, for cam1, a raw mono8 Image (decoded by
// python3-opencv); then import-recording -> track-markers --recording -> calibrate must give
// the rig of the hand-made log (track-markers --poses/--images -> calibrate).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_fixture.h"

namespace vergence::testing {
namespace {

using json = nlohmann::json;

constexpr std::int64_t kT0 = 1700000000LL * 1000000000LL;
constexpr std::int64_t kStep = 500000000LL;  // 0.5 s between poses
constexpr int kPoses = 20, kCameras = 3;

std::string SrcPath(const std::string& rel) { return std::string(VERGENCE_SOURCE_DIR) + "/" + rel; }

struct RealPose {
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
};

std::vector<RealPose> RealPoses() {
  const auto cols = CsvColumns(Slurp(SrcPath("data/real/poses.csv")));
  std::vector<RealPose> out;
  for (size_t k = 0; k < cols.at("x").size(); ++k) {
    auto v = [&](const char* n) { return std::stod(cols.at(n)[k]); };
    out.push_back({{v("x"), v("y"), v("z")},
                   Eigen::Quaterniond(v("qw"), v("qx"), v("qy"), v("qz")).normalized()});
  }
  return out;
}

Eigen::Isometry3d Iso(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() = q.toRotationMatrix();
  m.translation() = t;
  return m;
}

json Edge(const std::string& parent, const std::string& child, std::int64_t stamp,
          const Eigen::Isometry3d& m) {
  const Eigen::Quaterniond q(m.rotation());
  return {{"parent", parent},
          {"child", child},
          {"stamp", std::to_string(stamp)},
          {"t", {m.translation().x(), m.translation().y(), m.translation().z()}},
          {"q", {q.w(), q.x(), q.y(), q.z()}}};
}

std::string Image(int pose, int cam) {
  char name[64];
  std::snprintf(name, sizeof name, "data/real/images/pose%02d_cam%d.jpg", pose, cam);
  return SrcPath(name);
}

// The recording as make_import_recordings.py --decode reads it: base_link -> mount on
// /tf_static, mount -> flange on /tf at each pose, tool0 -> flange on /tf_static (walked
// against its direction), so that base_link -> tool0 is the real pose.
json Spec() {
  const Eigen::Isometry3d s =
      Iso({0.1, -0.2, 0.5},
          Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized())));
  const Eigen::Isometry3d x =
      Iso({0.0, 0.01, 0.12}, Eigen::Quaterniond(Eigen::AngleAxisd(-0.7, Eigen::Vector3d(0, 0, 1))));
  json topics = json::array({{{"name", "/tf"}, {"type", "tf2_msgs/msg/TFMessage"}},
                             {{"name", "/tf_static"}, {"type", "tf2_msgs/msg/TFMessage"}}});
  for (int c = 0; c < kCameras; ++c) {
    const std::string ns = "/cam" + std::to_string(c);
    topics.push_back(
        {{"name", ns + "/image"},
         {"type", c == 1 ? "sensor_msgs/msg/Image" : "sensor_msgs/msg/CompressedImage"}});
    topics.push_back({{"name", ns + "/camera_info"}, {"type", "sensor_msgs/msg/CameraInfo"}});
  }
  topics.push_back({{"name", "/tool_pose"}, {"type", "geometry_msgs/msg/PoseStamped"}});
  std::vector<std::pair<std::int64_t, json>> messages;
  messages.push_back(
      {kT0 - 1000000,
       {{"topic", 1},
        {"tf", {Edge("base_link", "mount", kT0, s), Edge("tool0", "flange", kT0, x)}}}});
  const json rig = json::parse(Slurp(SrcPath("data/real/intrinsics.json")));
  for (int c = 0; c < kCameras; ++c) {
    const json& cam = rig["cameras"][c];
    std::vector<double> k;
    for (const auto& row : cam["K"]) {
      for (const auto& v : row) k.push_back(v.get<double>());
    }
    messages.push_back({kT0 - 500000 + c,
                        {{"topic", 3 + 2 * c},
                         {"stamp", std::to_string(kT0)},
                         {"frame", "cam" + std::to_string(c)},
                         {"info",
                          {{"width", cam["image_size"][0]},
                           {"height", cam["image_size"][1]},
                           {"K", k},
                           {"D", cam["distortion"]}}}}});
  }
  const std::vector<RealPose> poses = RealPoses();
  for (int k = 0; k < kPoses; ++k) {
    const std::int64_t t = kT0 + k * kStep;
    const Eigen::Isometry3d m = s.inverse() * Iso(poses[k].p, poses[k].q) * x;
    messages.push_back({t, {{"topic", 0}, {"tf", {Edge("mount", "flange", t, m)}}}});
    // The same pose as a PoseStamped (for --pose-topic), stored as parsed from poses.csv.
    messages.push_back(
        {t + 1,
         {{"topic", 2 + 2 * kCameras},
          {"stamp", std::to_string(t)},
          {"frame", "base_link"},
          {"pose",
           {{"t", {poses[k].p.x(), poses[k].p.y(), poses[k].p.z()}},
            {"q", {poses[k].q.w(), poses[k].q.x(), poses[k].q.y(), poses[k].q.z()}}}}}});
    for (int c = 0; c < kCameras; ++c) {
      json im = {
          {"topic", 2 + 2 * c}, {"stamp", std::to_string(t)}, {"frame", "cam" + std::to_string(c)}};
      im[c == 1 ? "raw_from" : "jpeg"] = Image(k, c);
      messages.push_back({t + 2000000 + c * 1000, im});  // logged 2 ms after the stamp
    }
  }
  std::stable_sort(messages.begin(), messages.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  json list = json::array();
  for (auto& [log, m] : messages) {
    m["log"] = std::to_string(log);
    list.push_back(m);
  }
  return {{"topics", topics}, {"messages", list}};
}

struct RigCentres {
  std::vector<Eigen::Vector3d> c;
};
RigCentres Centres(const std::string& path) {
  const json rig = json::parse(Slurp(path));
  RigCentres out;
  for (const auto& cam : rig["cameras"]) {
    out.c.emplace_back(cam["c"][0].get<double>(), cam["c"][1].get<double>(),
                       cam["c"][2].get<double>());
  }
  return out;
}

class RecordingCli : public CliTest {
 protected:
  // The hand-made path, once for the suite.
  static void SetUpTestSuite() {
    hand_ = new fs::path(fs::temp_directory_path() /
                         ("vergence_RecordingCli_hand_" + std::to_string(::getpid())));
    fs::create_directories(*hand_);
    const std::string v = VERGENCE_BINARY;
    const Result t =
        Shell(v + " track-markers --poses " + SrcPath("data/real/poses.csv") + " --images " +
                  SrcPath("data/real/images") + " --cameras 3 --marker-id 9 -o " +
                  (*hand_ / "log.csv").string() + " --corners " + (*hand_ / "corners.csv").string(),
              *hand_);
    ASSERT_EQ(t.code, 0) << t.err;
    const Result c =
        Shell(v + " calibrate --log " + (*hand_ / "log.csv").string() + " --init " +
                  SrcPath("data/real/intrinsics.json") + " --points " +
                  (*hand_ / "corners.csv").string() + " -o " + (*hand_ / "rig.json").string(),
              *hand_);
    ASSERT_EQ(c.code, 0) << c.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*hand_);
    delete hand_;
  }

  // Writes the ROS recordings into dir_/rec (spec.json, import.mcap, stream.json, import.db3,
  // import.bag) with the real writers.
  void MakeRosRecordings() {
    const fs::path rec = dir_ / "rec";
    fs::create_directories(rec);
    Spit(rec / "spec_in.json", Spec().dump());
    const std::string py =
        "/usr/bin/python3 " + SrcPath("tests/recording/make_import_recordings.py");
    Result r = Shell(
        py + " --decode " + Quote((rec / "spec_in.json").string()) + " " + Quote(rec.string()),
        dir_);
    ASSERT_EQ(r.code, 0) << r.err;
    r = Shell("node " + SrcPath("tests/recording/make_import_mcap.mjs") + " " +
                  Quote((rec / "spec.json").string()) + " " + Quote(rec.string()),
              dir_);
    ASSERT_EQ(r.code, 0) << r.err << r.out;
    r = Shell(py + " --db3 " + Quote(rec.string()), dir_);
    ASSERT_EQ(r.code, 0) << r.err;
    r = Shell(py + " --bag " + Quote(rec.string()), dir_);
    ASSERT_EQ(r.code, 0) << r.err;
  }

  // motions.csv of an import in `dir`: the real poses at the image stamps, pixels empty.
  static void ExpectRealPoses(const std::string& dir) {
    const auto cols = CsvColumns([&] {
      std::string text = Slurp(dir + "/motions.csv");
      return text.substr(text.find('\n') + 1);  // the comment line
    }());
    const std::vector<RealPose> real = RealPoses();
    ASSERT_EQ(cols.at("x").size(), real.size());
    double worst = 0;
    for (size_t k = 0; k < real.size(); ++k) {
      EXPECT_EQ(cols.at("t")[k], std::to_string(k / 2) + (k % 2 ? ".500000000" : ".000000000"));
      const Eigen::Vector3d p(std::stod(cols.at("x")[k]), std::stod(cols.at("y")[k]),
                              std::stod(cols.at("z")[k]));
      const Eigen::Quaterniond q(std::stod(cols.at("qw")[k]), std::stod(cols.at("qx")[k]),
                                 std::stod(cols.at("qy")[k]), std::stod(cols.at("qz")[k]));
      worst = std::max({worst, (p - real[k].p).norm(), q.angularDistance(real[k].q)});
      EXPECT_EQ(cols.at("u1")[k], "");
    }
    EXPECT_LT(worst, 1e-9);
    std::printf("poses at the image stamps: largest difference %.3g (m or rad)\n", worst);
  }

  // import-recording ARGS -o DIR, then the poses at the image stamps against data/real, then
  // track-markers --recording and calibrate; the camera centres against the hand-made rig.
  void ImportTrackCalibrate(const std::string& import_args, const std::string& intrinsics) {
    const std::string dir = Out("imported");
    const Result imp = Run("import-recording " + import_args + " -o " + dir);
    ASSERT_EQ(imp.code, 0) << imp.err;
    EXPECT_NE(imp.out.find("20 rows, 60 images kept, 0 dropped"), std::string::npos) << imp.out;
    ExpectRealPoses(dir);
    const Result t = Run("track-markers --recording " + dir + " --marker-id 9 -o " +
                         Out("log.csv") + " --corners " + Out("corners.csv"));
    ASSERT_EQ(t.code, 0) << t.err;
    EXPECT_NE(t.out.find("60 images read, marker 9 found in 50"), std::string::npos) << t.out;
    const Result c = Run("calibrate --log " + Out("log.csv") + " --init " +
                         (intrinsics.empty() ? dir + "/intrinsics.json" : intrinsics) +
                         " --points " + Out("corners.csv") + " -o " + Out("rig.json"));
    ASSERT_EQ(c.code, 0) << c.err;
    const RigCentres hand = Centres((*hand_ / "rig.json").string());
    const RigCentres got = Centres(Out("rig.json"));
    ASSERT_EQ(got.c.size(), hand.c.size());
    double d = 0;
    for (size_t i = 0; i < got.c.size(); ++i) d = std::max(d, (got.c[i] - hand.c[i]).norm());
    std::printf("camera centres against the hand-made rig: largest difference %.3g m\n", d);
    // The same pixels (the JPEG bytes, or their decoded grey) and poses within 1e-11, which
    // track-markers writes with 9 decimals: the two logs are the same file but its comment,
    // so calibrate must find the same rig (0 measured); 1e-9 m leaves room for the last digit.
    EXPECT_LT(d, 1e-9);
  }

  std::string Out(const std::string& name) const { return (dir_ / name).string(); }
  static fs::path* hand_;
};
fs::path* RecordingCli::hand_ = nullptr;

TEST_F(RecordingCli, ImageFolderToRig) {
  const fs::path in = dir_ / "folder";
  const std::vector<RealPose> real = RealPoses();
  std::string poses = "t,x,y,z,qw,qx,qy,qz\n";
  const std::string raw = Slurp(SrcPath("data/real/poses.csv"));
  const auto cols = CsvColumns(raw);
  for (int k = 0; k < kPoses; ++k) {
    const std::int64_t t = kT0 + k * kStep;
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%lld.%09lld", static_cast<long long>(t / 1000000000),
                  static_cast<long long>(t % 1000000000));
    poses += std::string(stamp) + "," + cols.at("x")[k] + "," + cols.at("y")[k] + "," +
             cols.at("z")[k] + "," + cols.at("qw")[k] + "," + cols.at("qx")[k] + "," +
             cols.at("qy")[k] + "," + cols.at("qz")[k] + "\n";
    for (int c = 0; c < kCameras; ++c) {
      fs::create_directories(in / ("cam" + std::to_string(c)));
      fs::copy_file(Image(k, c), in / ("cam" + std::to_string(c)) / (std::to_string(t) + ".jpg"));
    }
  }
  Spit(in / "poses.csv", poses);
  ImportTrackCalibrate(in.string(), SrcPath("data/real/intrinsics.json"));
  const json rep = json::parse(Slurp(Out("imported") + "/import.json"));
  EXPECT_EQ(rep["input"]["kind"], "image-folder");

  // The clock offset written back into this import: refused without one (nothing written),
  // then a given offset of 0 through the trajectory (robot.csv): every camera's time_offset,
  // every other field as import-recording wrote it, and the rig of the logged poses.
  const std::string dir = Out("imported"), rig = Out("rig_offset.json");
  const std::string calibrate = "calibrate --log " + Out("log.csv") + " --init " +
                                SrcPath("data/real/intrinsics.json") + " --points " +
                                Out("corners.csv") + " -o " + rig + " --update-import " + dir;
  const Result none = Run(calibrate);
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("--update-import"), std::string::npos) << none.err;
  EXPECT_NE(none.err.find("--time-offset"), std::string::npos) << none.err;
  EXPECT_FALSE(fs::exists(rig));
  EXPECT_EQ(json::parse(Slurp(dir + "/import.json")), rep);
  const Result c = Run(calibrate + " --trajectory " + dir + "/robot.csv --time-offset 0");
  ASSERT_EQ(c.code, 0) << c.err;
  json back = json::parse(Slurp(dir + "/import.json"));
  ASSERT_EQ(back["cameras"].size(), static_cast<size_t>(kCameras));
  for (json& cam : back["cameras"]) {
    EXPECT_EQ(cam["time_offset"],
              json({{"s", 0.0}, {"std_s", nullptr}, {"mode", "fixed"}, {"rig", rig}}));
    cam.erase("time_offset");
  }
  EXPECT_EQ(back, rep);
  const RigCentres logged = Centres(Out("rig.json")), offset = Centres(rig);
  ASSERT_EQ(offset.c.size(), logged.c.size());
  for (size_t i = 0; i < offset.c.size(); ++i) EXPECT_LT((offset.c[i] - logged.c[i]).norm(), 1e-6);
  // Not an import folder: exit 2, and neither the rig nor anything else is written.
  fs::remove(rig);
  const Result bad =
      Run("calibrate --log " + Out("log.csv") + " --init " + SrcPath("data/real/intrinsics.json") +
          " --points " + Out("corners.csv") + " -o " + rig + " --trajectory " + dir +
          "/robot.csv --time-offset 0 " + "--update-import " + in.string());
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_FALSE(fs::exists(rig));
}

TEST_F(RecordingCli, McapToRig) {
  MakeRosRecordings();
  ImportTrackCalibrate(Out("rec/import.mcap") + " --base base_link --tool tool0", "");
  const json rep = json::parse(Slurp(Out("imported") + "/import.json"));
  EXPECT_EQ(rep["input"]["kind"], "mcap");
  EXPECT_EQ(rep["robot"]["path"], json({"base_link", "mount", "flange", "tool0"}));
  // Logged 2 ms (and c us) after the stamp.
  EXPECT_NEAR(rep["cameras"][1]["log_time_minus_stamp_s"]["median"].get<double>(), 0.002001, 1e-9);
  // The tool pose from a PoseStamped topic instead of tf.
  const Result by_pose = Run("import-recording " + Out("rec/import.mcap") +
                             " --pose-topic /tool_pose -o " + Out("by_pose"));
  ASSERT_EQ(by_pose.code, 0) << by_pose.err;
  ExpectRealPoses(Out("by_pose"));
  EXPECT_EQ(json::parse(Slurp(Out("by_pose") + "/import.json"))["robot"]["source"],
            "pose_topic /tool_pose");
  // Cut off halfway (a crash while recording): refused, or read up to the cut with
  // --allow-truncated and the reader's notice in import.json.
  const std::string whole = Slurp(Out("rec/import.mcap"));
  Spit(dir_ / "cut.mcap", whole.substr(0, whole.size() / 2));
  const Result refused = Run("import-recording " + Out("cut.mcap") +
                             " --base base_link --tool tool0 -o " + Out("cut"));
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("--allow-truncated"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(Out("cut")));
  const Result cut = Run("import-recording " + Out("cut.mcap") +
                         " --base base_link --tool tool0 --allow-truncated -o " + Out("cut"));
  ASSERT_EQ(cut.code, 0) << cut.err;
  EXPECT_NE(cut.err.find("vergence: notice: "), std::string::npos) << cut.err;
  const json cut_report = json::parse(Slurp(Out("cut") + "/import.json"));
  EXPECT_EQ(cut_report["notices"].size(), 1u);
  EXPECT_GT(cut_report["rows"].get<int>(), 0);
  EXPECT_LT(cut_report["rows"].get<int>(), kPoses);
  // intrinsics.json is data/real's (K, size, distortion).
  const json got = json::parse(Slurp(Out("imported") + "/intrinsics.json"));
  const json want = json::parse(Slurp(SrcPath("data/real/intrinsics.json")));
  for (int c = 0; c < kCameras; ++c) {
    EXPECT_EQ(got["cameras"][c]["K"], want["cameras"][c]["K"]);
    EXPECT_EQ(got["cameras"][c]["image_size"], want["cameras"][c]["image_size"]);
  }
}

TEST_F(RecordingCli, Rosbag2SqliteToRig) {
  MakeRosRecordings();
  ImportTrackCalibrate(Out("rec/import.db3") + " --base base_link --tool tool0", "");
  EXPECT_EQ(json::parse(Slurp(Out("imported") + "/import.json"))["input"]["kind"],
            "rosbag2-sqlite");
  // The same messages as a rosbag2 folder of two split files.
  const Result folder = Run("import-recording " + Out("rec/import_rosbag2") +
                            " --base base_link --tool tool0 -o " + Out("from_folder"));
  ASSERT_EQ(folder.code, 0) << folder.err;
  ExpectRealPoses(Out("from_folder"));
  EXPECT_EQ(json::parse(Slurp(Out("from_folder") + "/import.json"))["images_kept"], 60);
}

TEST_F(RecordingCli, Ros1BagToRig) {
  MakeRosRecordings();
  std::string cams;
  for (int c = 0; c < kCameras; ++c) {
    const std::string n = "cam" + std::to_string(c);
    cams += " --camera " + n + "=/" + n + "/image,/" + n + "/camera_info";
  }
  ImportTrackCalibrate(Out("rec/import.bag") + " --base base_link --tool tool0" + cams, "");
  EXPECT_EQ(json::parse(Slurp(Out("imported") + "/import.json"))["input"]["kind"], "ros1-bag");
}

TEST_F(RecordingCli, TrackMarkersRecordingRefusesWhatIsNotAnImport) {
  fs::create_directories(dir_ / "empty");
  Result r = Run("track-markers --recording " + Out("empty") + " --marker-id 9 -o " + Out("l.csv"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not an imported recording (no import.json"), std::string::npos) << r.err;
  r = Run("track-markers --recording " + Out("empty") + " --poses p.csv --marker-id 9 -o " +
          Out("l.csv"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("excludes"), std::string::npos) << r.err;
  r = Run("track-markers --marker-id 9 -o " + Out("l.csv"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--poses, --images and --cameras are required without --recording"),
            std::string::npos)
      << r.err;
  // An import whose images.csv names a row motions.csv does not have.
  fs::create_directories(dir_ / "bad");
  Spit(dir_ / "bad/import.json", R"({"format": "vergence.import/1", "cameras": [{"name": "a"}]})");
  Spit(dir_ / "bad/motions.csv", "t,x,y,z,qw,qx,qy,qz,u1,v1\n0,0,0,0,1,0,0,0,,\n");
  Spit(dir_ / "bad/images.csv", "row,camera,t,file\n3,a,0,images/a/000003.png\n");
  r = Run("track-markers --recording " + Out("bad") + " --marker-id 9 -o " + Out("l.csv"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("images.csv:2: column 'row': expected a row of motions.csv (0..0), got '3'"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(Out("l.csv")));
}

}  // namespace
}  // namespace vergence::testing
