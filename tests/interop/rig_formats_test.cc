#include "vergence/interop/rig_formats.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "testing/input_error.h"
#include "vergence/geometry/camera.h"
#include "vergence/io/rig_json.h"
#include "vergence/plugins/rig_loader.h"
#include "vergence/util/atomic_file.h"

namespace vergence::interop {
namespace {

using testing::ExpectInputError;

// A rig of `n` cameras in general position: random rotations and centres, intrinsics with
// (optionally) skew and 5 or 8 distortion terms.
geometry::Rig Random(std::mt19937* rng, int n, bool skew, int distortion_terms) {
  std::uniform_real_distribution<double> u(-1, 1);
  geometry::Rig rig;
  for (int i = 0; i < n; ++i) {
    geometry::Camera c;
    c.name = "cam_" + std::string(1, static_cast<char>('a' + i));
    const Eigen::Quaterniond q(Eigen::Vector4d(u(*rng), u(*rng), u(*rng), u(*rng)).normalized());
    c.R = q.toRotationMatrix();
    c.c = Eigen::Vector3d(u(*rng), u(*rng), u(*rng)) * 2.0;
    c.K << 800 + 100 * u(*rng), skew ? 0.5 * u(*rng) : 0.0, 320 + 10 * u(*rng), 0,
        790 + 100 * u(*rng), 240 + 10 * u(*rng), 0, 0, 1;
    for (int k = 0; k < distortion_terms; ++k) c.distortion.push_back(0.05 * u(*rng));
    c.width = 640 + 2 * i;
    c.height = 480;
    c.has_intrinsics = c.has_extrinsics = true;
    rig.cameras.push_back(c);
  }
  return rig;
}

struct Held {
  bool intrinsics, pose;
};

void ExpectSame(const geometry::Rig& a, const geometry::Rig& b, Held held,
                const std::string& what) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size()) << what;
  for (size_t i = 0; i < a.cameras.size(); ++i) {
    const geometry::Camera &x = a.cameras[i], &y = b.cameras[i];
    EXPECT_EQ(x.name, y.name) << what;
    if (held.intrinsics) {
      ASSERT_TRUE(y.has_intrinsics) << what;
      EXPECT_LE((x.K - y.K).cwiseAbs().maxCoeff(), 1e-12) << what << " K of " << x.name;
      ASSERT_EQ(x.distortion.size(), y.distortion.size()) << what;
      for (size_t k = 0; k < x.distortion.size(); ++k) {
        EXPECT_NEAR(x.distortion[k], y.distortion[k], 1e-15) << what;
      }
      EXPECT_EQ(x.width, y.width) << what;
      EXPECT_EQ(x.height, y.height) << what;
    } else {
      EXPECT_FALSE(y.has_intrinsics) << what;
    }
    if (held.pose) {
      ASSERT_TRUE(y.has_extrinsics) << what;
      EXPECT_LE((x.R - y.R).cwiseAbs().maxCoeff(), 1e-12) << what << " R of " << x.name;
      EXPECT_LE((x.c - y.c).cwiseAbs().maxCoeff(), 1e-12) << what << " c of " << x.name;
    } else {
      EXPECT_FALSE(y.has_extrinsics) << what;
    }
  }
}

// Renders and parses back (one file per camera where the format needs it).
geometry::Rig RoundTrip(const geometry::Rig& rig, RigFormat f, const std::string& name,
                        const WriteOptions& wo = {}, const ReadOptions& ro = {}) {
  const Rendered r = RenderRig(rig, f, name, wo);
  std::vector<geometry::Rig> parts;
  std::vector<std::string> names;
  for (const OutputFile& file : r.files) {
    EXPECT_EQ(DetectFormat(file.path, file.content), f) << file.path;
    parts.push_back(ParseRig(file.path, file.content, f, ro).rig);
    names.push_back(file.path);
  }
  return MergeRigs(parts, names);
}

TEST(RigFormats, EveryFormatRoundTripsWhatItHolds) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const geometry::Rig rig = Random(&rng, 1 + trial % 3, true, trial % 2 ? 8 : 5);
    const geometry::Rig radtan = Random(&rng, 1 + trial % 3, false, 4);
    ExpectSame(rig, RoundTrip(rig, RigFormat::kVergence, "r.json"), {true, true}, "vergence");
    for (const char* ext : {"r.yaml", "r.xml", "r.json"}) {
      ExpectSame(rig, RoundTrip(rig, RigFormat::kOpenCv, ext), {true, true}, ext);
    }
    ExpectSame(rig, RoundTrip(rig, RigFormat::kRos, "r-{camera}.yaml"), {true, false}, "ros");
    for (CameraFrame frame : {CameraFrame::kOptical, CameraFrame::kBody}) {
      WriteOptions wo;
      wo.camera_frame = frame;
      for (auto [f, name] : {std::pair{RigFormat::kTf, "r.tf"},
                             {RigFormat::kUrdf, "r.urdf"},
                             {RigFormat::kMoveit, "r.launch"},
                             {RigFormat::kEasyHandeye2, "r-{camera}.calib"}}) {
        ExpectSame(rig, RoundTrip(rig, f, name, wo), {false, true}, FormatName(f));
      }
    }
    // Kalibr: relative poses only; --world with the first camera puts them back.
    const geometry::Rig chain = RoundTrip(radtan, RigFormat::kKalibr, "camchain.yaml");
    EXPECT_LE(chain.cameras[0].c.norm(), 1e-15);
    geometry::Rig world;
    world.cameras = {radtan.cameras[0]};
    ExpectSame(radtan, PlaceInWorld(chain, world, "world"), {true, true}, "kalibr");
  }
}

// Camera names go into XML attributes (URDF links and joints, MoveIt node names and args):
// markup characters in them are escaped, so the file parses and every name comes back.
TEST(RigFormats, XmlFormatsKeepNamesWithMarkupCharacters) {
  std::mt19937 rng(19);
  geometry::Rig rig = Random(&rng, 3, false, 5);
  rig.cameras[0].name = "a&b<\"c>";
  rig.cameras[1].name = "d'e&amp;f";
  rig.cameras[2].name = "g]]>--h";
  for (CameraFrame frame : {CameraFrame::kOptical, CameraFrame::kBody}) {
    WriteOptions wo;
    wo.camera_frame = frame;
    wo.base_frame = "base<&>--";
    ReadOptions ro;
    ro.base_frame = wo.base_frame;
    for (auto [f, name] :
         {std::pair{RigFormat::kUrdf, "r.urdf"}, {RigFormat::kMoveit, "r.launch"}}) {
      ExpectSame(rig, RoundTrip(rig, f, name, wo, ro), {false, true}, FormatName(f));
    }
  }
}

TEST(RigFormats, OpenCvReadsTheOtherLayouts) {
  // cameraMatrix / distCoeffs and rvec + tvec; top-level maps named by camera.
  const std::string text = R"(%YAML:1.0
---
left:
   cameraMatrix: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]
   distCoeffs: [ 0.1, -0.01, 0., 0. ]
   image_size: [ 640, 480 ]
   rvec: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ 0., 0., 1.5707963267948966 ]
   tvec: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ 1., 2., 3. ]
)";
  const geometry::Rig rig = ParseRig("a.yaml", text, DetectFormat("a.yaml", text)).rig;
  ASSERT_EQ(rig.cameras.size(), 1u);
  const geometry::Camera& c = rig.cameras[0];
  EXPECT_EQ(c.name, "left");
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.distortion.size(), 4u);
  // R = Rz(90°), t = (1, 2, 3): c = -Rᵀ t.
  EXPECT_NEAR((c.R - geometry::RotZ(M_PI / 2)).cwiseAbs().maxCoeff(), 0, 1e-15);
  EXPECT_NEAR((c.c - Eigen::Vector3d(-2, 1, -3)).norm(), 0, 1e-15);
}

TEST(RigFormats, OpenCvStereoCalibrateLayout) {
  // p2 = R p1 + T with camera 1 at the origin.
  const std::string text = R"(%YAML:1.0
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 700., 0., 300., 0., 700., 200., 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
M2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 710., 0., 310., 0., 710., 210., 0., 0., 1. ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.1, 0., 0., 0., 0. ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -0.3, 0., 0. ]
)";
  const geometry::Rig rig = ParseRig("s.yml", text, RigFormat::kOpenCv).rig;
  ASSERT_EQ(rig.cameras.size(), 2u);
  EXPECT_TRUE(rig.cameras[0].has_extrinsics);
  EXPECT_NEAR((rig.cameras[1].c - Eigen::Vector3d(0.3, 0, 0)).norm(), 0, 1e-15);
  EXPECT_DOUBLE_EQ(rig.cameras[1].K(0, 0), 710.0);
  EXPECT_DOUBLE_EQ(rig.cameras[1].distortion[0], -0.1);
}

TEST(RigFormats, TfLinesInEveryForm) {
  // The same transform as flags, ROS 2 positional (quaternion, then yaw pitch roll), ROS 1
  // with a period, a shell continuation and a Python launch file.
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Quaterniond q(R);
  char quat[200];
  std::snprintf(quat, sizeof quat, "%.17g %.17g %.17g %.17g", q.x(), q.y(), q.z(), q.w());
  const std::vector<std::string> texts = {
      std::string(
          "ros2 run tf2_ros static_transform_publisher --x 1 --y 2 --z 3 --roll 0.1 "
          "--pitch -0.2 --yaw 0.3 --frame-id base_link --child-frame-id cam_optical_frame\n"),
      "ros2 run tf2_ros static_transform_publisher 1 2 3 " + std::string(quat) +
          " base_link cam_optical_frame\n",
      "# a comment: static_transform_publisher 9 9 9 0 0 0 a b\nrosrun tf "
      "static_transform_publisher "
      "1 2 3 0.3 -0.2 0.1 /base_link /cam_optical_frame 100\n",
      "ros2 run tf2_ros static_transform_publisher \\\n  --x 1 --y 2 --z 3 --yaw 0.3 --pitch -0.2 "
      "\\\n  --roll 0.1 --frame-id base_link --child-frame-id cam_optical_frame &\n",
      "Node(\n  package='tf2_ros',\n  executable='static_transform_publisher',\n  arguments=[\n"
      "    '--frame-id', 'base_link', '--child-frame-id', 'cam_optical_frame',\n"
      "    '--x', '1', '--y', '2', '--z', '3',  # metres\n"
      "    '--roll', '0.1', '--pitch', '-0.2', '--yaw', '0.3',\n  ],\n)\n"};
  for (const std::string& t : texts) {
    ASSERT_EQ(DetectFormat("x.txt", t), RigFormat::kTf) << t;
    const geometry::Rig rig = ParseRig("x.txt", t, RigFormat::kTf).rig;
    ASSERT_EQ(rig.cameras.size(), 1u) << t;
    EXPECT_EQ(rig.cameras[0].name, "cam");
    EXPECT_LE((rig.cameras[0].R.transpose() - R).cwiseAbs().maxCoeff(), 1e-15) << t;
    EXPECT_LE((rig.cameras[0].c - Eigen::Vector3d(1, 2, 3)).norm(), 1e-15) << t;
  }
}

TEST(RigFormats, ChainsAreComposedAndBodyFramesTurned) {
  // base -> camera_link (body, REP 103) -> camera_optical_frame (the standard rpy
  // -pi/2, 0, -pi/2): the camera's optical frame looks along the body's x axis.
  const std::string t =
      "ros2 run tf2_ros static_transform_publisher --x 1 --y 0 --z 0.5 --yaw 3.141592653589793 "
      "--frame-id base_link --child-frame-id camera_link\n"
      "ros2 run tf2_ros static_transform_publisher --roll -1.5707963267948966 --yaw "
      "-1.5707963267948966 --frame-id camera_link --child-frame-id camera_color_optical_frame\n";
  const geometry::Rig rig = ParseRig("chain.txt", t, RigFormat::kTf).rig;
  ASSERT_EQ(rig.cameras.size(), 1u);
  EXPECT_EQ(rig.cameras[0].name, "camera_color");
  // The body x axis points along -x of the base (yaw pi): so does the optical axis.
  EXPECT_LE((rig.cameras[0].OpticalAxis() - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-12);
  // The same camera given by its body frame only (auto: "_link" is a body frame).
  const std::string body =
      "ros2 run tf2_ros static_transform_publisher --x 1 --y 0 --z 0.5 --yaw 3.141592653589793 "
      "--frame-id base_link --child-frame-id camera_link\n";
  const ReadResult b = ParseRig("body.txt", body, RigFormat::kTf);
  EXPECT_LE((b.rig.cameras[0].R - rig.cameras[0].R).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_EQ(b.warnings.size(), 1u);
  EXPECT_NE(b.warnings[0].find("body frame"), std::string::npos);
  // Image down (optical y) is the base's -z when the body's z is up.
  EXPECT_LE((rig.cameras[0].R.row(1).transpose() - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
}

TEST(RigFormats, UrdfLeavesOutCamerasBehindMovableJoints) {
  const std::string urdf = R"(<?xml version="1.0"?>
<robot name="cell">
  <link name="world"/><link name="base_link"/><link name="arm"/><link name="wrist_cam_optical_frame"/>
  <link name="left_optical_frame"/>
  <joint name="w" type="fixed"><parent link="world"/><child link="base_link"/>
    <origin xyz="0 0 1" rpy="0 0 0"/></joint>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="arm"/>
    <origin xyz="0 0 0.3"/></joint>
  <joint name="c" type="fixed"><parent link="arm"/><child link="wrist_cam_optical_frame"/></joint>
  <joint name="l" type="fixed"><parent link="base_link"/><child link="left_optical_frame"/>
    <origin xyz="0.5 0 0.2" rpy="0 1.5707963267948966 0"/></joint>
</robot>)";
  ReadOptions ro;
  ro.base_frame = "base_link";
  const ReadResult r = ParseRig("cell.urdf", urdf, RigFormat::kUrdf, ro);
  ASSERT_EQ(r.rig.cameras.size(), 1u);
  EXPECT_EQ(r.rig.cameras[0].name, "left");
  EXPECT_LE((r.rig.cameras[0].c - Eigen::Vector3d(0.5, 0, 0.2)).norm(), 1e-15);  // in base_link
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("wrist_cam_optical_frame"), std::string::npos);
  // Without --base-frame: the one root (world), 1 m lower.
  EXPECT_NEAR(ParseRig("cell.urdf", urdf, RigFormat::kUrdf).rig.cameras[0].c.z(), 1.2, 1e-15);
}

TEST(RigFormats, EasyHandeyeLayouts) {
  const std::string eh2 = R"(parameters:
  name: demo
  calibration_type: eye_on_base
  robot_base_frame: panda_link0
  robot_effector_frame: panda_link8
  tracking_base_frame: cam0_optical_frame
  tracking_marker_frame: marker
  freehand_robot_movement: true
transform:
  translation: {x: 1.0, y: -0.5, z: 0.25}
  rotation: {x: 0, y: 0, z: 0.7071067811865476, w: 0.7071067811865476}
)";
  const geometry::Rig a = ParseRig("a.calib", eh2, DetectFormat("a.calib", eh2)).rig;
  ASSERT_EQ(a.cameras.size(), 1u);
  EXPECT_EQ(a.cameras[0].name, "cam0");
  EXPECT_LE((a.cameras[0].c - Eigen::Vector3d(1, -0.5, 0.25)).norm(), 1e-15);
  EXPECT_LE((a.cameras[0].R.transpose() - geometry::RotZ(M_PI / 2)).cwiseAbs().maxCoeff(), 1e-15);
  const std::string ros1 = R"(eye_on_hand: false
robot_base_frame: base
tracking_base_frame: cam0_optical_frame
transformation: {x: 1.0, y: -0.5, z: 0.25, qx: 0, qy: 0, qz: 0.7071067811865476, qw: 0.7071067811865476}
)";
  const geometry::Rig b = ParseRig("b.yaml", ros1, DetectFormat("b.yaml", ros1)).rig;
  EXPECT_LE((b.cameras[0].c - a.cameras[0].c).norm(), 1e-15);
  std::string in_hand = eh2;
  in_hand.replace(in_hand.find("eye_on_base"), 11, "eye_in_hand");
  ExpectInputError([&] { ParseRig("h.calib", in_hand, RigFormat::kEasyHandeye2); }, "eye-in-hand");
}

TEST(RigFormats, ErrorsNameTheFileTheLineAndTheField) {
  ExpectInputError([] { DetectFormat("e.yaml", "  \n"); }, "e.yaml: the file is empty");
  ExpectInputError([] { DetectFormat("x.yaml", "a: 1\n"); }, "not a rig format vergence knows");
  ExpectInputError(
      [] {
        ParseRig("k.yaml", "cam0:\n  camera_model: omni\n  intrinsics: [1, 1, 1, 1]\n",
                 RigFormat::kKalibr);
      },
      "k.yaml:2: field 'cam0.camera_model': camera model 'omni' is not supported");
  ExpectInputError(
      [] {
        ParseRig("k.yaml",
                 "cam0:\n  camera_model: pinhole\n  intrinsics: [1, 1, 1]\n"
                 "  resolution: [640, 480]\n",
                 RigFormat::kKalibr);
      },
      "k.yaml:3: field 'cam0.intrinsics': expected 4 numbers, got 3");
  ExpectInputError(
      [] {
        ParseRig("k.yaml",
                 "cam0:\n  camera_model: pinhole\n  intrinsics: [1, 1, 1, 1]\n"
                 "  distortion_model: equidistant\n  resolution: [640, 480]\n",
                 RigFormat::kKalibr);
      },
      "distortion model 'equidistant' is not supported");
  ExpectInputError(
      [] {
        ParseRig("t.txt", "static_transform_publisher 1 2 3 0 0 0 2 base cam\n", RigFormat::kTf);
      },
      "t.txt:1: expected a unit quaternion");
  ExpectInputError(
      [] {
        ParseRig("t.txt", "static_transform_publisher 1 2 nan 0 0 0 base cam\n", RigFormat::kTf);
      },
      "expected a finite number, got 'nan'");
  ExpectInputError([] { ParseRig("u.urdf", "<robot><joint>", RigFormat::kUrdf); },
                   "u.urdf:1: not valid XML");
  ExpectInputError(
      [] {
        ParseRig("r.yaml",
                 "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
                 "  data: [1, 0, 0, 0, 1, 0, 0, 0]\n",
                 RigFormat::kRos);
      },
      "r.yaml:6: field 'camera_matrix.data': expected 9 numbers, got 8");
  ExpectInputError(
      [] {
        ParseRig("r.yaml",
                 "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: "
                 "[1, 0, 0, 0, 1, 0, 0, 0, 1]}\ndistortion_model: equidistant\n",
                 RigFormat::kRos);
      },
      "distortion model 'equidistant' is not supported");
  // A reflection given as R.
  ExpectInputError(
      [] {
        ParseRig("o.yml",
                 "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                 "   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\nR: !!opencv-matrix\n   rows: 3\n"
                 "   cols: 3\n   dt: d\n   data: [ -1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
                 "T: [ 0., 0., 0. ]\n",
                 RigFormat::kOpenCv);
      },
      "field 'R': not a rotation: det R = -1");
  ExpectInputError([] { ParseFormat("kalbr", "--to"); }, "did you mean 'kalibr'");
}

TEST(RigFormats, WritersRefuseWhatTheFormatCannotHold) {
  std::mt19937 rng(3);
  const geometry::Rig skewed = Random(&rng, 2, true, 5);
  ExpectInputError([&] { RenderRig(skewed, RigFormat::kKalibr, "c.yaml"); },
                   "which Kalibr's pinhole [fu fv pu pv] cannot hold");
  geometry::Rig k3 = Random(&rng, 2, false, 5);
  k3.cameras[0].distortion[4] = 0.0;
  k3.cameras[1].distortion[4] = 0.01;
  ExpectInputError([&] { RenderRig(k3, RigFormat::kKalibr, "c.yaml"); },
                   "camera 'cam_b': has k3 = 0.01");
  ExpectInputError([&] { RenderRig(k3, RigFormat::kRos, "left.yaml"); },
                   "put {camera} in the output name");
  geometry::Rig intrinsics_only = k3;
  intrinsics_only.cameras[0].has_extrinsics = false;
  ExpectInputError([&] { RenderRig(intrinsics_only, RigFormat::kTf, "t.txt"); },
                   "camera 'cam_a' has no pose");
  const Rendered ros = RenderRig(k3, RigFormat::kRos, "{camera}.yaml");
  ASSERT_EQ(ros.files.size(), 2u);
  EXPECT_EQ(ros.files[1].path, "cam_b.yaml");
  ASSERT_FALSE(ros.warnings.empty());
  EXPECT_NE(ros.warnings.back().find("holds no camera pose"), std::string::npos);
}

// A file of the source tree.
std::string SourceText(const std::string& relative) {
  std::ifstream in(std::string(VERGENCE_SOURCE_DIR) + "/" + relative, std::ios::binary);
  EXPECT_TRUE(in.good()) << relative;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double OrthonormalityError(const Eigen::Matrix3d& R) {
  return (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

TEST(RigFormats, RotationMatricesReadAreMadeOrthonormal) {
  // data/interop/camchain.yaml with one entry of cam1's rotation changed by 2.6e-8 (within
  // the 1e-6 a rotation is accepted to): the camera's R is the nearest rotation, so that Rᵀ
  // inverts it and the pose written back reads the same. Kept as the file gives it, c = -Rᵀ t
  // moved by 1.6e-9 in one round trip.
  std::string kalibr = SourceText("data/interop/camchain.yaml");
  const std::string entry = "0.99985955186898279";
  ASSERT_NE(kalibr.find(entry), std::string::npos);
  kalibr.replace(kalibr.find(entry), entry.size(), "0.99985952593449134");
  const geometry::Rig chain = ParseRig("camchain.yaml", kalibr, RigFormat::kKalibr).rig;
  ASSERT_EQ(chain.cameras.size(), 2u);
  const Eigen::Matrix3d& R = chain.cameras[1].R;
  EXPECT_LE(OrthonormalityError(R), 4e-15);         // a few units of rounding
  EXPECT_NEAR(R(1, 1), 0.99985952593449134, 1e-7);  // the file's matrix, to its error
  EXPECT_NEAR(R(1, 0), 0.016602719643832621, 1e-7);
  const geometry::Rig again =
      ParseRig("c.yaml", RenderRig(chain, RigFormat::kKalibr, "c.yaml").files[0].content,
               RigFormat::kKalibr)
          .rig;
  EXPECT_LE((again.cameras[1].c - chain.cameras[1].c).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE((again.cameras[1].R - R).cwiseAbs().maxCoeff(), 1e-15);

  // The same for stereoCalibrate's R in an OpenCV file.
  auto matrix = [](const std::string& key, const std::string& data) {
    return key + ": !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ " + data + " ]\n";
  };
  const std::string stereo = "%YAML:1.0\n" + matrix("M1", "700, 0, 300, 0, 700, 200, 0, 0, 1") +
                             matrix("M2", "710, 0, 310, 0, 710, 210, 0, 0, 1") +
                             matrix("R", "1.0000003, 0, 0, 0, 1, 0, 0, 0, 1") +
                             "D1: [ 0, 0, 0, 0, 0 ]\nD2: [ 0, 0, 0, 0, 0 ]\nT: [ -0.3, 0, 0 ]\n";
  const geometry::Rig s = ParseRig("s.yml", stereo, RigFormat::kOpenCv).rig;
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_LE(OrthonormalityError(s.cameras[1].R), 4e-15);
  EXPECT_NEAR(s.cameras[1].R(0, 0), 1.0, 1e-15);  // the nearest rotation is the identity
}

TEST(RigFormats, UrdfRollPitchYawHoldRotationsNearGimbalLock) {
  // A pitch of ±(90° - d): yaw from R(1,0) and R(0,0) (both of order cos p) is off by about
  // 1e-16 / cos p; the written angles must still give the rotation back to rounding (found by
  // the urdf fuzz target with a body frame: d = 2e-10 came back 1.4e-7 off).
  for (const double d : {0.0, 1e-13, 2e-10, 1e-8, 1e-6, 0.1}) {
    for (const double sign : {1.0, -1.0}) {
      const Eigen::Matrix3d world_from_camera =
          (Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(sign * (M_PI / 2 - d), Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
              .toRotationMatrix();
      geometry::Rig rig;
      rig.cameras.resize(1);
      rig.cameras[0].name = "cam";
      rig.cameras[0].R = world_from_camera.transpose();
      rig.cameras[0].c = Eigen::Vector3d(1, 2, 3);
      rig.cameras[0].has_extrinsics = true;
      const geometry::Rig again = RoundTrip(rig, RigFormat::kUrdf, "r.urdf");
      ASSERT_EQ(again.cameras.size(), 1u);
      EXPECT_LE((again.cameras[0].R - rig.cameras[0].R).cwiseAbs().maxCoeff(), 1e-14)
          << "d = " << d << ", sign " << sign;
    }
  }
}

TEST(RigFormats, NamesInsideAFileDoNotChangeItsDetectedFormat) {
  // A camera named after the tf command: its easy_handeye2, ROS and Kalibr files are still
  // detected by their keys (found by the easy_handeye fuzz target).
  std::mt19937 rng(13);
  geometry::Rig rig = Random(&rng, 1, false, 4);
  rig.cameras[0].name = "static_transform_publisher";
  for (auto [f, name] : {std::pair{RigFormat::kEasyHandeye2, "r.calib"},
                         {RigFormat::kEasyHandeye2, "r.yaml"},
                         {RigFormat::kRos, "r.yaml"},
                         {RigFormat::kKalibr, "r.yaml"}}) {
    const Rendered r = RenderRig(rig, f, name);
    ASSERT_EQ(r.files.size(), 1u);
    ASSERT_NE(r.files[0].content.find("static_transform_publisher"), std::string::npos)
        << r.files[0].content;
    EXPECT_EQ(DetectFormat(name, r.files[0].content), f) << r.files[0].content;
  }
}

TEST(RigFormats, TfFramesAreOneWordAndTheCommandAWordOfItsOwn) {
  // A Python launch file's quoted frame may hold anything; a frame the tf and moveit writers
  // cannot write back as one word is refused (found by the tf fuzz target: a form feed).
  ExpectInputError(
      [] {
        ParseRig("l.py",
                 "Node(executable='static_transform_publisher', arguments=[\n"
                 "  '--frame-id', 'base_link', '--child-frame-id', 'cam optical_frame',\n])\n",
                 RigFormat::kTf);
      },
      "l.py:1: frame name 'cam...' has byte 0x20 at position 4");
  // The command's name inside a frame name is no command.
  const std::string line =
      "ros2 run tf2_ros static_transform_publisher --x 1 --frame-id base_link --child-frame-id "
      "x_static_transform_publisher_optical_frame\n";
  const geometry::Rig rig = ParseRig("t.sh", line, RigFormat::kTf).rig;
  ASSERT_EQ(rig.cameras.size(), 1u);
  EXPECT_EQ(rig.cameras[0].name, "x_static_transform_publisher");
  ExpectSame(rig, RoundTrip(rig, RigFormat::kTf, "t.sh"), {false, true}, "tf");
}

TEST(RigFormats, FramesAndTopicsNamingCamerasAreNamesTheirWritersKeep) {
  // Bytes that are not ASCII in a frame or topic did not survive yaml-cpp's emitter (found by
  // the easy_handeye and kalibr fuzz targets); a space not the URDF and tf writers. YAML and
  // shell formats keep ROS names; XML ones (URDF, MoveIt) any printable ASCII word, escaped.
  ExpectInputError(
      [] {
        ParseRig("e.calib",
                 "parameters:\n  calibration_type: eye_on_base\n"
                 "  tracking_base_frame: cam0_o\x90rame\ntransform:\n"
                 "  translation: {x: 1, y: 0, z: 0}\n  rotation: {x: 0, y: 0, z: 0, w: 1}\n",
                 RigFormat::kEasyHandeye2);
      },
      "frame name 'cam0_o...' has byte 0x90 at position 7");
  ExpectInputError(
      [] {
        ParseRig("u.urdf",
                 "<robot name='r'><joint name='j' type='fixed'><parent link='base_link'/>"
                 "<child link='left cam'/></joint></robot>",
                 RigFormat::kUrdf);
      },
      "u.urdf:1: frame name 'left...' has byte 0x20 at position 5");
  ExpectInputError(
      [] {
        ParseRig("u.urdf",
                 "<robot name='r'><joint name='j' type='fixed'><parent link='base_link'/>"
                 "<child link=''/></joint></robot>",
                 RigFormat::kUrdf);
      },
      "u.urdf:1: frame '' names no camera");
  const ReadResult xml = ParseRig("u.urdf",
                                  "<robot name='r'><joint name='j' type='fixed'><parent "
                                  "link='base_link'/><child link='a&amp;b&lt;&quot;c'/></joint>"
                                  "</robot>",
                                  RigFormat::kUrdf);
  ASSERT_EQ(xml.rig.cameras.size(), 1u);
  EXPECT_EQ(xml.rig.cameras[0].name, "a&b<\"c");
  ExpectInputError(
      [] {
        ParseRig("t.launch", "static_transform_publisher 0 0 0 0 0 0 base a&b\n", RigFormat::kTf);
      },
      "frame name 'a...' has byte 0x26 at position 2");
  std::string kalibr = SourceText("data/interop/camchain.yaml");
  kalibr.replace(kalibr.find("/left/image_raw"), 15, "/left/im age_raw");
  ExpectInputError([&] { ParseRig("k.yaml", kalibr, RigFormat::kKalibr); },
                   "k.yaml:7: field 'cam0.rostopic': rostopic '/left/im...' has byte 0x20");
}

TEST(RigFormats, OpenCvHoldsOnePoseOnlyCamera) {
  // A rig of one camera with a pose and no intrinsics (read from tf or URDF, say): written
  // flat it had no camera_matrix and was no camera when read back (found by the opencv fuzz
  // target).
  std::mt19937 rng(17);
  geometry::Rig rig = Random(&rng, 1, false, 4);
  rig.cameras[0].has_intrinsics = false;
  rig.cameras[0].width = rig.cameras[0].height = 0;
  for (const char* name : {"p.yaml", "p.xml", "p.json"}) {
    ExpectSame(rig, RoundTrip(rig, RigFormat::kOpenCv, name), {false, true}, name);
  }
}

TEST(RigFormats, MalformedOpenCvAndEasyHandeyeFilesAreInputErrors) {
  // Inputs the fuzz targets found (tests/fuzz/corpus/*/regression-*).
  // A matrix declaring more entries than its data: refused before OpenCV allocates it.
  ExpectInputError(
      [] {
        ParseRig("big.yaml",
                 "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 100000\n   cols: 100000\n"
                 "   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n",
                 RigFormat::kOpenCv);
      },
      "field 'camera_matrix': rows x cols = 100000 x 100000 entries, but the data has 9");
  // A NUL byte: OpenCV 4.6's XML parser dereferenced a null pointer.
  const std::string xml = SourceText("tests/fuzz/corpus/opencv_rig/regression-nul-byte-in-xml.xml");
  ASSERT_NE(xml.find('\0'), std::string::npos);
  ExpectInputError([&] { ParseRig("n.xml", xml, RigFormat::kOpenCv); }, "n.xml:1: a NUL byte");
  // OpenCV's YAML parser threw std::length_error.
  ExpectInputError(
      [] {
        ParseRig(
            "l.yaml",
            SourceText("tests/fuzz/corpus/opencv_rig/regression-length-error-in-yaml-key.yaml"),
            RigFormat::kOpenCv);
      },
      "OpenCV cannot read this FileStorage file");
  // easy_handeye2 "parameters" that are not a mapping: yaml-cpp's BadSubscript escaped.
  ExpectInputError(
      [] {
        ParseRig("p.calib",
                 "parameters: \"name: demo\"\ntransform:\n  translation: {x: 1, y: 0, z: 0}\n"
                 "  rotation: {x: 0, y: 0, z: 0, w: 1}\n",
                 RigFormat::kEasyHandeye2);
      },
      "p.calib:1: field 'parameters': expected a mapping");
}

TEST(RigFormats, MergeAndPick) {
  std::mt19937 rng(5);
  const geometry::Rig a = Random(&rng, 2, false, 5);
  ExpectInputError(
      [&] {
        MergeRigs({a, a}, {"a.json", "b.json"});
      },
      "camera 'cam_a' is in a.json and in b.json");
  const geometry::Rig picked = PickCameras(a, "cam_b,1", "out");
  ASSERT_EQ(picked.cameras.size(), 2u);
  EXPECT_EQ(picked.cameras[0].name, "cam_b");
  ExpectInputError([&] { PickCameras(a, "cam_c", "out"); }, "no camera 'cam_c'");
}

// The numbers of a Kalibr camchain's text, read without YAML: per top-level `camN:` block,
// each `key: [a, b, ...]` list and the rows `- [...]` under `T_cn_cnm1:`, and `rostopic`.
struct CamchainText {
  std::map<std::string, std::vector<double>> lists;
  std::vector<std::vector<double>> T;
  std::string rostopic;
};
std::vector<double> NumbersIn(const std::string& text) {
  std::vector<double> v;
  std::istringstream in(text.substr(text.find('[') + 1, text.rfind(']') - text.find('[') - 1));
  for (std::string n; std::getline(in, n, ',');) v.push_back(std::stod(n));
  return v;
}
std::vector<CamchainText> ReadCamchainText(const std::string& path) {
  std::ifstream f(path);
  std::vector<CamchainText> cams;
  bool in_t = false;
  for (std::string line; std::getline(f, line);) {
    if (line.empty()) continue;
    if (line[0] != ' ') {  // camN:
      cams.emplace_back();
      in_t = false;
      continue;
    }
    const size_t first = line.find_first_not_of(' ');
    const std::string body = line.substr(first);
    if (body.rfind("- [", 0) == 0 && in_t) {
      cams.back().T.push_back(NumbersIn(body));
      continue;
    }
    const size_t colon = body.find(':');
    const std::string key = body.substr(0, colon), value = body.substr(colon + 1);
    in_t = key == "T_cn_cnm1";
    if (key == "rostopic") cams.back().rostopic = value.substr(value.find_first_not_of(' '));
    if (value.find('[') != std::string::npos) cams.back().lists[key] = NumbersIn(value);
  }
  return cams;
}

// A committed Kalibr camchain loads with the values its text holds: intrinsics, distortion,
// resolution, the name from the topic, and cam1's pose from T_cn_cnm1 (p_cam1 = T p_cam0;
// cam0 is the world, so R = T's rotation and the centre is −Rᵀ t).
TEST(RigFormats, AKalibrFileLoadsTheValuesItHolds) {
  const std::string path = std::string(VERGENCE_SOURCE_DIR) + "/data/interop/camchain.yaml";
  const std::vector<CamchainText> text = ReadCamchainText(path);
  ASSERT_EQ(text.size(), 2u);
  const io::RigFile f = plugins::ReadRig(path);
  EXPECT_EQ(f.format, "kalibr");
  ASSERT_EQ(f.rig.cameras.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const CamchainText& t = text[i];
    const geometry::Camera& c = f.rig.cameras[i];
    SCOPED_TRACE("cam" + std::to_string(i));
    EXPECT_EQ("/" + c.name + "/image_raw", t.rostopic);
    const std::vector<double>& k = t.lists.at("intrinsics");
    ASSERT_EQ(k.size(), 4u);
    EXPECT_EQ(c.K(0, 0), k[0]);
    EXPECT_EQ(c.K(1, 1), k[1]);
    EXPECT_EQ(c.K(0, 2), k[2]);
    EXPECT_EQ(c.K(1, 2), k[3]);
    EXPECT_EQ(c.K(0, 1), 0.0);
    const std::vector<double>& d = t.lists.at("distortion_coeffs");
    ASSERT_GE(c.distortion.size(), d.size());
    for (size_t j = 0; j < c.distortion.size(); ++j) {
      EXPECT_EQ(c.distortion[j], j < d.size() ? d[j] : 0.0) << j;
    }
    EXPECT_EQ(c.width, static_cast<int>(t.lists.at("resolution")[0]));
    EXPECT_EQ(c.height, static_cast<int>(t.lists.at("resolution")[1]));
  }
  EXPECT_LE((f.rig.cameras[0].R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE(f.rig.cameras[0].c.norm(), 1e-15);
  ASSERT_EQ(text[1].T.size(), 4u);
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (int r = 0; r < 3; ++r) {
    ASSERT_EQ(text[1].T[r].size(), 4u);
    for (int k = 0; k < 3; ++k) R(r, k) = text[1].T[r][k];
    t[r] = text[1].T[r][3];
  }
  EXPECT_LE((f.rig.cameras[1].R - R).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((f.rig.cameras[1].c - (-R.transpose() * t)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RigFormats, TheRigLoaderReadsOtherFormatsThroughThisLibrary) {
  // plugins::ReadRig (what every command and the Python module use) reads a file of another tool
  // through this library; io alone refuses it, naming the file.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "vergence_interop";
  std::filesystem::create_directories(dir);
  std::mt19937 rng(11);
  const geometry::Rig rig = Random(&rng, 2, false, 4);
  const std::string path = (dir / "camchain.yaml").string();
  WriteFileAtomic(path, RenderRig(rig, RigFormat::kKalibr, path).files[0].content);
  const io::RigFile f = plugins::ReadRig(path);
  EXPECT_EQ(f.format, "kalibr");
  ExpectInputError([&] { io::ReadVergenceRig(path); }, "camchain.yaml");
  ASSERT_EQ(f.rig.cameras.size(), 2u);
  EXPECT_EQ(f.document["cameras"][1]["name"], "cam_b");
}

}  // namespace
}  // namespace vergence::interop
