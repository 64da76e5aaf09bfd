// OpenCV FileStorage (YAML with %YAML:1.0 and !!opencv-matrix, XML, JSON), read and written
// through cv::FileStorage itself.
// Eigen before OpenCV's Eigen bridge (opencv/opencv#17366).
#include "vergence/interop/internal.h"
// clang-format off
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
// clang-format on

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "vergence/util/error.h"

namespace vergence::interop::internal {
namespace {

std::string Field(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

// The first of `keys` present in `node`, or an empty node.
cv::FileNode FirstOf(const cv::FileNode& node, std::initializer_list<const char*> keys,
                     std::string* found) {
  for (const char* k : keys) {
    const cv::FileNode n = node[k];
    if (!n.empty()) {
      *found = k;
      return n;
    }
  }
  return cv::FileNode();
}

cv::Mat ReadMat(const cv::FileNode& n, const std::string& path, const std::string& field) {
  cv::Mat m;
  try {
    if (n.isMap()) {
      // OpenCV allocates rows x cols before it reads the data: refuse sizes the data cannot
      // fill first (a file declaring 10⁵ x 10⁵ would allocate 80 GB).
      const cv::FileNode rows = n["rows"], cols = n["cols"], data = n["data"];
      Require(rows.isInt() && cols.isInt() && data.isSeq(),
              "expected an opencv-matrix (rows, cols, dt, data) or a list of numbers", path, 0,
              field);
      const int64_t cells = static_cast<int64_t>(static_cast<int>(rows)) * static_cast<int>(cols);
      Require(static_cast<int>(rows) >= 0 && static_cast<int>(cols) >= 0 &&
                  cells <= static_cast<int64_t>(data.size()),
              "rows x cols = " + std::to_string(static_cast<int>(rows)) + " x " +
                  std::to_string(static_cast<int>(cols)) + " entries, but the data has " +
                  std::to_string(data.size()),
              path, 0, field);
      n >> m;
    } else if (n.isSeq()) {  // a plain list of numbers (e.g. [k1, k2, p1, p2])
      std::vector<double> v;
      for (const cv::FileNode& e : n) {
        Require(e.isReal() || e.isInt(), "expected numbers", path, 0, field);
        v.push_back(static_cast<double>(e));
      }
      m = cv::Mat(v, true);
    }
  } catch (const cv::Exception& e) {
    throw InputError(Where(path, 0, field) + "not a matrix OpenCV can read: " + e.err);
  }
  Require(!m.empty(), "expected an opencv-matrix (or a list of numbers)", path, 0, field);
  m.convertTo(m, CV_64F);
  for (int i = 0; i < static_cast<int>(m.total()); ++i) {
    Require(std::isfinite(m.at<double>(i)), "expected finite numbers", path, 0, field);
  }
  return m;
}

Eigen::MatrixXd ReadMatrix(const cv::FileNode& n, int rows, int cols, const std::string& path,
                           const std::string& field) {
  cv::Mat m = ReadMat(n, path, field);
  if (rows * cols == static_cast<int>(m.total()) && (m.rows == 1 || m.cols == 1) &&
      (rows == 1 || cols == 1)) {
    m = m.reshape(1, rows);
  }
  Require(m.rows == rows && m.cols == cols,
          "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix, got " +
              std::to_string(m.rows) + "x" + std::to_string(m.cols),
          path, 0, field);
  Eigen::MatrixXd e;
  cv::cv2eigen(m, e);
  return e;
}

int ReadInt(const cv::FileNode& n, const std::string& path, const std::string& field) {
  Require(n.isInt() || n.isReal(), "expected a whole number", path, 0, field);
  const double v = static_cast<double>(n);
  Require(v >= 0 && v == std::floor(v) && v < 1e6, "expected a whole number of pixels >= 0", path,
          0, field);
  return static_cast<int>(v);
}

bool HasCameraMatrix(const cv::FileNode& n) {
  return n.isMap() &&
         (!n["camera_matrix"].empty() || !n["cameraMatrix"].empty() || !n["K"].empty());
}

// One camera from a map with camera_matrix, distortion, image size and (optionally) R + T or
// rvec + tvec (world to camera).
geometry::Camera ReadCamera(const cv::FileNode& n, const std::string& name, const std::string& path,
                            const std::string& prefix) {
  geometry::Camera cam;
  cam.name = name;
  std::string key;
  if (cv::FileNode k = FirstOf(n, {"camera_matrix", "cameraMatrix", "K"}, &key); !k.empty()) {
    cam.K = ReadMatrix(k, 3, 3, path, Field(prefix, key));
    cam.has_intrinsics = true;
  }
  if (cv::FileNode d =
          FirstOf(n, {"distortion_coefficients", "distCoeffs", "dist_coeffs", "D"}, &key);
      !d.empty()) {
    const cv::Mat m = ReadMat(d, path, Field(prefix, key));
    Require(m.rows == 1 || m.cols == 1, "expected a row or column of coefficients", path, 0,
            Field(prefix, key));
    cam.distortion = Distortion(std::vector<double>(m.begin<double>(), m.end<double>()),
                                Where(path, 0, Field(prefix, key)));
  }
  if (!n["image_width"].empty() || !n["image_height"].empty()) {
    Require(!n["image_width"].empty() && !n["image_height"].empty(),
            "give both image_width and image_height", path, 0, prefix);
    cam.width = ReadInt(n["image_width"], path, Field(prefix, "image_width"));
    cam.height = ReadInt(n["image_height"], path, Field(prefix, "image_height"));
  } else if (cv::FileNode s = FirstOf(n, {"image_size", "imageSize"}, &key); !s.empty()) {
    const Eigen::MatrixXd wh = ReadMatrix(s, 2, 1, path, Field(prefix, key));
    Require(wh(0) >= 0 && wh(1) >= 0 && wh(0) == std::floor(wh(0)) && wh(1) == std::floor(wh(1)),
            "expected [width, height] in whole pixels", path, 0, Field(prefix, key));
    cam.width = static_cast<int>(wh(0));
    cam.height = static_cast<int>(wh(1));
  }
  if (cam.width == 0 || cam.height == 0) cam.width = cam.height = 0;
  std::string rkey, tkey;
  const cv::FileNode r = FirstOf(n, {"R", "rvec"}, &rkey);
  const cv::FileNode t = FirstOf(n, {"T", "t", "tvec"}, &tkey);
  Require(r.empty() == t.empty(),
          "give a rotation (R or rvec) and a translation (T or tvec) together, world to camera",
          path, 0, prefix.empty() ? (r.empty() ? tkey : rkey) : prefix);
  if (!r.empty()) {
    Eigen::Matrix3d R;
    if (rkey == "rvec") {
      const Eigen::Vector3d rv = ReadMatrix(r, 3, 1, path, Field(prefix, rkey));
      const double a = rv.norm();
      R = a > 0 ? Eigen::AngleAxisd(a, rv / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
    } else {
      R = ReadMatrix(r, 3, 3, path, Field(prefix, rkey));
      R = CheckedRotation(R, Where(path, 0, Field(prefix, rkey)));
    }
    const Eigen::Vector3d T = ReadMatrix(t, 3, 1, path, Field(prefix, tkey));
    cam.R = R;
    cam.c = -R.transpose() * T;
    cam.has_extrinsics = true;
  }
  Require(cam.has_intrinsics || cam.has_extrinsics,
          "expected a camera: camera_matrix (or cameraMatrix) and/or R + T", path, 0,
          prefix.empty() ? "(top level)" : prefix);
  return cam;
}

std::string NodeName(const cv::FileNode& n, const std::string& fallback) {
  for (const char* k : {"camera_name", "name"}) {
    if (!n[k].empty() && n[k].isString()) return static_cast<std::string>(n[k]);
  }
  return fallback;
}

}  // namespace

ReadResult ReadOpenCv(const std::string& path, const std::string& text) {
  // OpenCV's parsers read the text as a C string: a NUL byte inside it ends a line early and
  // its XML parser then dereferences a null pointer (OpenCV 4.6). No text format holds one.
  if (const size_t nul = text.find('\0'); nul != std::string::npos) {
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + nul, '\n'));
    throw InputError(Where(path, line) + "a NUL byte (offset " + std::to_string(nul) +
                     "): not a text file");
  }
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& e) {
    throw InputError(Where(path) + "OpenCV cannot read this FileStorage file: " + e.err);
  } catch (const std::length_error& e) {
    // OpenCV 4.6 throws this on some malformed files (the regression input of the fuzz target).
    throw InputError(Where(path) + "OpenCV cannot read this FileStorage file: " + e.what());
  }
  Require(fs.isOpened(), "OpenCV cannot read this FileStorage file", path);
  const cv::FileNode root = fs.root();
  Require(root.isMap(), "expected a FileStorage map at the top level", path);
  ReadResult out;
  if (HasCameraMatrix(root)) {  // one camera, flat
    out.rig.cameras.push_back(ReadCamera(root, NodeName(root, "cam1"), path, ""));
  } else if (!root["M1"].empty() || !root["M2"].empty()) {
    // cv::stereoCalibrate: M1 D1 M2 D2 (intrinsics), R T (camera 2 from camera 1).
    for (const char* k : {"M1", "D1", "M2", "D2", "R", "T"}) {
      Require(
          !root[k].empty(),
          std::string("a stereoCalibrate file needs M1, D1, M2, D2, R and T; ") + k + " is missing",
          path, 0, k);
    }
    geometry::Camera c1, c2;
    c1.name = "cam1";
    c2.name = "cam2";
    c1.K = ReadMatrix(root["M1"], 3, 3, path, "M1");
    c2.K = ReadMatrix(root["M2"], 3, 3, path, "M2");
    c1.has_intrinsics = c2.has_intrinsics = true;
    for (auto [cam, key] : {std::pair{&c1, "D1"}, std::pair{&c2, "D2"}}) {
      const cv::Mat d = ReadMat(root[key], path, key);
      cam->distortion =
          Distortion(std::vector<double>(d.begin<double>(), d.end<double>()), Where(path, 0, key));
    }
    const Eigen::Matrix3d R =
        CheckedRotation(ReadMatrix(root["R"], 3, 3, path, "R"), Where(path, 0, "R"));
    const Eigen::Vector3d T = ReadMatrix(root["T"], 3, 1, path, "T");
    c1.has_extrinsics = true;  // camera 1 is the chain's frame
    c2.R = R;
    c2.c = -R.transpose() * T;
    c2.has_extrinsics = true;
    for (geometry::Camera* c : {&c1, &c2}) {
      if (!root["image_width"].empty() && !root["image_height"].empty()) {
        c->width = ReadInt(root["image_width"], path, "image_width");
        c->height = ReadInt(root["image_height"], path, "image_height");
      }
    }
    out.rig.cameras = {c1, c2};
  } else if (!root["cameras"].empty()) {
    const cv::FileNode cams = root["cameras"];
    Require(cams.isSeq(), "expected a sequence of camera maps", path, 0, "cameras");
    int i = 0;
    for (const cv::FileNode& c : cams) {
      const std::string field = "cameras[" + std::to_string(i++) + "]";
      Require(c.isMap(), "expected a camera map", path, 0, field);
      out.rig.cameras.push_back(ReadCamera(c, NodeName(c, "cam" + std::to_string(i)), path, field));
    }
  } else {  // top-level maps named by camera
    for (const cv::FileNode& c : root) {
      if (HasCameraMatrix(c)) out.rig.cameras.push_back(ReadCamera(c, c.name(), path, c.name()));
    }
  }
  if (out.rig.cameras.empty()) {
    std::string keys;
    for (const std::string& k : root.keys()) keys += (keys.empty() ? "" : ", ") + k;
    throw InputError(Where(path) +
                     "no camera in this OpenCV file: expected camera_matrix (or cameraMatrix), "
                     "M1/M2 (stereoCalibrate), a 'cameras' sequence or maps of cameras; the file "
                     "has " +
                     (keys.empty() ? std::string("no keys") : keys));
  }
  return out;
}

namespace {

cv::Mat ToMat(const Eigen::MatrixXd& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}

void WriteCamera(cv::FileStorage& fs, const geometry::Camera& cam, bool with_name) {
  if (with_name) fs << "name" << cam.name;
  if (cam.width > 0) fs << "image_width" << cam.width << "image_height" << cam.height;
  if (cam.has_intrinsics) {
    fs << "camera_matrix" << ToMat(cam.K);
    std::vector<double> d = cam.distortion;
    if (d.empty()) d.assign(5, 0.0);
    fs << "distortion_coefficients" << cv::Mat(d, true);
  }
  if (cam.has_extrinsics) {
    fs << "R" << ToMat(cam.R);
    fs << "T" << ToMat(-cam.R * cam.c);
  }
}

}  // namespace

Rendered WriteOpenCv(const geometry::Rig& rig, const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  const int fmt = ext == ".xml"    ? cv::FileStorage::FORMAT_XML
                  : ext == ".json" ? cv::FileStorage::FORMAT_JSON
                                   : cv::FileStorage::FORMAT_YAML;
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | fmt);
  // One camera with intrinsics flat (the layout of OpenCV's calibration samples); a pose-only
  // camera in the 'cameras' list, the layout that reads one back (a flat file is a camera
  // by its camera_matrix).
  if (rig.cameras.size() == 1 && rig.cameras[0].has_intrinsics) {
    fs << "camera_name" << rig.cameras[0].name;
    WriteCamera(fs, rig.cameras[0], false);
  } else {
    fs << "cameras"
       << "[";
    for (const geometry::Camera& cam : rig.cameras) {
      fs << "{";
      WriteCamera(fs, cam, true);
      fs << "}";
    }
    fs << "]";
  }
  Rendered r;
  r.files.push_back({path, fs.releaseAndGetString()});
  return r;
}

}  // namespace vergence::interop::internal
