// ROS camera_info YAML (the camera_calibration_parsers layout): one camera's intrinsics.
#include <cmath>

#include "vergence/interop/internal.h"
#include "vergence/util/error.h"

namespace vergence::interop::internal {
namespace {

// {rows, cols, data} of a camera_info matrix.
std::vector<double> RosMatrix(const YAML::Node& doc, const std::string& key, int rows, int cols,
                              const std::string& path) {
  const YAML::Node m = Key(doc, key, path, "");
  const int r = YamlPixels(Key(m, "rows", path, key), path, key + ".rows");
  const int c = YamlPixels(Key(m, "cols", path, key), path, key + ".cols");
  Require((rows < 0 || r == rows) && (cols < 0 || c == cols),
          "expected " + std::to_string(rows < 0 ? r : rows) + "x" +
              std::to_string(cols < 0 ? c : cols) + ", got " + std::to_string(r) + "x" +
              std::to_string(c),
          At(path, m), 0, key);
  return YamlNumbers(Key(m, "data", path, key), path, key + ".data", r * c);
}

}  // namespace

ReadResult ReadRos(const std::string& path, const std::string& text) {
  const YAML::Node doc = LoadYaml(text, path);
  Require(doc.IsMap(), "expected a camera_info mapping (image_width, camera_matrix, ...)", path);
  geometry::Camera cam;
  cam.name = doc["camera_name"] ? YamlString(doc["camera_name"], path, "camera_name") : "camera";
  cam.width = YamlPixels(Key(doc, "image_width", path, ""), path, "image_width");
  cam.height = YamlPixels(Key(doc, "image_height", path, ""), path, "image_height");
  if (cam.width == 0 || cam.height == 0) cam.width = cam.height = 0;
  const std::vector<double> k = RosMatrix(doc, "camera_matrix", 3, 3, path);
  cam.K = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(k.data());
  cam.has_intrinsics = true;
  ReadResult out;
  const std::string model = doc["distortion_model"]
                                ? YamlString(doc["distortion_model"], path, "distortion_model")
                                : "plumb_bob";
  Require(model == "plumb_bob" || model == "rational_polynomial",
          "distortion model '" + model +
              "' is not supported: vergence reads plumb_bob (k1 k2 p1 p2 k3) and "
              "rational_polynomial (k1 k2 p1 p2 k3 k4 k5 k6)",
          path, 0, "distortion_model");
  if (doc["distortion_coefficients"]) {
    const std::vector<double> d = RosMatrix(doc, "distortion_coefficients", 1, -1, path);
    const size_t want = model == "plumb_bob" ? 5 : 8;
    Require(
        d.size() == want || (model == "plumb_bob" && d.size() == 4) || d.empty(),
        model + " has " + std::to_string(want) + " coefficients, got " + std::to_string(d.size()),
        path, 0, "distortion_coefficients");
    cam.distortion = Distortion(d, Where(path, 0, "distortion_coefficients"));
  }
  if (doc["rectification_matrix"]) {
    const std::vector<double> r = RosMatrix(doc, "rectification_matrix", 3, 3, path);
    const Eigen::Matrix3d R =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.data());
    if ((R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9) {
      out.warnings.push_back(path +
                             ": rectification_matrix is not the identity: it rotates the "
                             "rectified stereo frame and is not used (vergence uses K and D of "
                             "the raw image)");
    }
  }
  if (doc["projection_matrix"]) RosMatrix(doc, "projection_matrix", 3, 4, path);  // checked
  out.rig.cameras.push_back(cam);
  return out;
}

std::string WriteRosCamera(const geometry::Camera& cam, std::vector<std::string>* warnings) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  auto matrix = [&](const char* key, int rows, int cols, const std::vector<double>& data) {
    e << YAML::Key << key << YAML::Value << YAML::BeginMap << YAML::Key << "rows" << YAML::Value
      << rows << YAML::Key << "cols" << YAML::Value << cols << YAML::Key << "data" << YAML::Value
      << YAML::Flow << data << YAML::EndMap;
  };
  std::vector<double> k, p;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) k.push_back(cam.K(r, c));
    for (int c = 0; c < 3; ++c) p.push_back(cam.K(r, c));
    p.push_back(0.0);
  }
  std::vector<double> d = cam.distortion;
  const bool rational = d.size() == 8;
  d.resize(rational ? 8 : 5, 0.0);
  e << YAML::BeginMap;
  e << YAML::Key << "image_width" << YAML::Value << cam.width;
  e << YAML::Key << "image_height" << YAML::Value << cam.height;
  e << YAML::Key << "camera_name" << YAML::Value << cam.name;
  matrix("camera_matrix", 3, 3, k);
  e << YAML::Key << "distortion_model" << YAML::Value
    << (rational ? "rational_polynomial" : "plumb_bob");
  matrix("distortion_coefficients", 1, static_cast<int>(d.size()), d);
  matrix("rectification_matrix", 3, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1});
  matrix("projection_matrix", 3, 4, p);
  e << YAML::EndMap;
  if (cam.width == 0) {
    warnings->push_back(cam.name +
                        ": no image size in the rig: image_width and image_height "
                        "are written as 0");
  }
  return std::string(e.c_str()) + "\n";
}

}  // namespace vergence::interop::internal
