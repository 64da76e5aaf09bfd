// Kalibr camchain YAML: cam0, cam1, ... with pinhole intrinsics [fu fv pu pv], radtan
// distortion [k1 k2 r1 r2] (OpenCV's k1 k2 p1 p2), resolution [w h] and T_cn_cnm1 (the
// previous camera's frame to this one's: p_cn = T p_cnm1). Cameras are placed relative to cam0.
#include <algorithm>
#include <cmath>
#include <map>

#include "vergence/interop/internal.h"
#include "vergence/util/error.h"

namespace vergence::interop::internal {
namespace {

// "/left/image_raw" -> "left"; "/stereo/left/image_raw" -> "stereo_left".
std::string NameOfTopic(std::string topic) {
  while (!topic.empty() && topic.front() == '/') topic.erase(0, 1);
  const size_t slash = topic.rfind('/');
  if (slash != std::string::npos && topic.compare(slash + 1, 5, "image") == 0) {
    topic.resize(slash);
  }
  std::replace(topic.begin(), topic.end(), '/', '_');
  return topic;
}

}  // namespace

ReadResult ReadKalibr(const std::string& path, const std::string& text) {
  const YAML::Node doc = LoadYaml(text, path);
  Require(doc.IsMap(), "expected a Kalibr camchain (cam0, cam1, ...)", path);
  ReadResult out;
  Pose cam_from_chain;  // T_cn_cam0
  for (int n = 0;; ++n) {
    const std::string key = "cam" + std::to_string(n);
    const YAML::Node c = doc[key];
    if (!c) break;
    Require(c.IsMap(), "expected a camera mapping", At(path, c), 0, key);
    const std::string model =
        YamlString(Key(c, "camera_model", path, key), path, key + ".camera_model");
    Require(model == "pinhole",
            "camera model '" + model +
                "' is not supported: vergence reads Kalibr's pinhole model (with radtan or no "
                "distortion); omni, eucm and ds need their own projection",
            At(path, c), 0, key + ".camera_model");
    geometry::Camera cam;
    if (c["rostopic"]) {
      const std::string topic = YamlString(c["rostopic"], path, key + ".rostopic");
      RequireRosName(topic, "rostopic", Where(At(path, c["rostopic"]), 0, key + ".rostopic"));
      cam.name = NameOfTopic(topic);
    }
    if (cam.name.empty()) cam.name = key;
    const std::vector<double> in =
        YamlNumbers(Key(c, "intrinsics", path, key), path, key + ".intrinsics", 4);
    cam.K << in[0], 0, in[2], 0, in[1], in[3], 0, 0, 1;
    cam.has_intrinsics = true;
    const std::string dm = c["distortion_model"]
                               ? YamlString(c["distortion_model"], path, key + ".distortion_model")
                               : "none";
    Require(dm == "radtan" || dm == "none",
            "distortion model '" + dm +
                "' is not supported: vergence reads radtan (Kalibr's name for OpenCV's k1 k2 p1 "
                "p2, ROS's plumb_bob without k3) and none; equidistant and fov are other models",
            At(path, c), 0, key + ".distortion_model");
    if (dm == "radtan") {
      cam.distortion = Distortion(
          YamlNumbers(Key(c, "distortion_coeffs", path, key), path, key + ".distortion_coeffs", 4),
          Where(path, 0, key + ".distortion_coeffs"));
    }
    const std::vector<double> res =
        YamlNumbers(Key(c, "resolution", path, key), path, key + ".resolution", 2);
    Require(
        res[0] >= 1 && res[1] >= 1 && res[0] == std::floor(res[0]) && res[1] == std::floor(res[1]),
        "expected [width, height] in whole pixels", At(path, c), 0, key + ".resolution");
    cam.width = static_cast<int>(res[0]);
    cam.height = static_cast<int>(res[1]);
    if (n > 0) {
      const YAML::Node t = Key(c, "T_cn_cnm1", path, key);
      Require(t.IsSequence() && t.size() == 4, "expected 4 rows of 4 numbers", At(path, t), 0,
              key + ".T_cn_cnm1");
      Eigen::Matrix4d T;
      for (int r = 0; r < 4; ++r) {
        const std::vector<double> row =
            YamlNumbers(t[r], path, key + ".T_cn_cnm1[" + std::to_string(r) + "]", 4);
        for (int k = 0; k < 4; ++k) T(r, k) = row[k];
      }
      Require((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() <= 1e-9,
              "the last row of a rigid transform is [0, 0, 0, 1]", At(path, t), 0,
              key + ".T_cn_cnm1");
      Pose step{T.topLeftCorner<3, 3>(), T.topRightCorner<3, 1>()};
      step.R = CheckedRotation(step.R, Where(At(path, t), 0, key + ".T_cn_cnm1"));
      cam_from_chain = step * cam_from_chain;
    }
    // Our camera pose: p_cam = R (r - c) = T_cam_chain r.
    cam.R = cam_from_chain.R;
    cam.c = -cam_from_chain.R.transpose() * cam_from_chain.t;
    cam.has_extrinsics = true;
    out.rig.cameras.push_back(cam);
  }
  Require(!out.rig.cameras.empty(), "no cam0: a Kalibr camchain has keys cam0, cam1, ...", path);
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    const std::string k = it->first.as<std::string>("");
    if (k.rfind("cam", 0) == 0 && k.size() > 3 &&
        k.find_first_not_of("0123456789", 3) == std::string::npos &&
        std::stoul(k.substr(3)) >= out.rig.cameras.size()) {
      throw InputError(Where(At(path, it->first), 0, k) +
                       "cameras must be numbered cam0, cam1, ... without gaps (cam" +
                       std::to_string(out.rig.cameras.size()) + " is missing)");
    }
  }
  return out;
}

std::string WriteKalibr(const geometry::Rig& rig, std::vector<std::string>* warnings) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap;
  Pose prev;  // T_cnm1_world
  for (size_t n = 0; n < rig.cameras.size(); ++n) {
    const geometry::Camera& cam = rig.cameras[n];
    const std::string what = "camera '" + cam.name + "'";
    Require(cam.has_intrinsics, "has no intrinsics: a Kalibr camchain needs them", what);
    Require(cam.has_extrinsics || rig.cameras.size() == 1,
            "has no pose: a Kalibr camchain of several cameras needs every camera's pose", what);
    Require(std::abs(cam.K(0, 1)) == 0.0,
            "has skew " + Num(cam.K(0, 1)) + ", which Kalibr's pinhole [fu fv pu pv] cannot hold",
            what);
    Require(cam.width > 0, "has no image size: Kalibr's resolution needs it", what);
    std::vector<double> d = cam.distortion;
    for (size_t k = 4; k < d.size(); ++k) {
      Require(d[k] == 0.0,
              "has k" + std::to_string(k - 1) + " = " + Num(d[k]) +
                  ", which Kalibr's radtan model (k1 k2 r1 r2) cannot hold",
              what);
    }
    d.resize(4, 0.0);
    e << YAML::Key << "cam" + std::to_string(n) << YAML::Value << YAML::BeginMap;
    const Pose cam_from_world{cam.R, -cam.R * cam.c};
    if (n > 0) {
      const Pose step = cam_from_world * prev.Inverse();  // T_cn_cnm1
      e << YAML::Key << "T_cn_cnm1" << YAML::Value << YAML::BeginSeq;
      for (int r = 0; r < 4; ++r) {
        std::vector<double> row = {r < 3 ? step.R(r, 0) : 0.0, r < 3 ? step.R(r, 1) : 0.0,
                                   r < 3 ? step.R(r, 2) : 0.0, r < 3 ? step.t(r) : 1.0};
        e << YAML::Flow << row;
      }
      e << YAML::EndSeq;
      e << YAML::Key << "cam_overlaps" << YAML::Value << YAML::Flow
        << std::vector<int>{static_cast<int>(n) - 1};
    }
    prev = cam_from_world;
    e << YAML::Key << "camera_model" << YAML::Value << "pinhole";
    e << YAML::Key << "distortion_coeffs" << YAML::Value << YAML::Flow << d;
    e << YAML::Key << "distortion_model" << YAML::Value << "radtan";
    e << YAML::Key << "intrinsics" << YAML::Value << YAML::Flow
      << std::vector<double>{cam.K(0, 0), cam.K(1, 1), cam.K(0, 2), cam.K(1, 2)};
    e << YAML::Key << "resolution" << YAML::Value << YAML::Flow
      << std::vector<int>{cam.width, cam.height};
    e << YAML::Key << "rostopic" << YAML::Value << "/" + cam.name + "/image_raw";
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  if (!rig.cameras.empty() && rig.cameras[0].has_extrinsics &&
      (rig.cameras[0].c.norm() > 0 ||
       (rig.cameras[0].R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 0)) {
    warnings->push_back(
        "a Kalibr camchain holds the cameras relative to cam0 only: cam0's pose in the world ('" +
        rig.cameras[0].name +
        "') is not written; read it back with the world option and a rig or hand-eye file of that "
        "camera");
  }
  return std::string(e.c_str()) + "\n";
}

}  // namespace vergence::interop::internal
