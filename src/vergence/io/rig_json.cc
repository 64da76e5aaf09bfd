#include "vergence/io/rig_json.h"

#include <cmath>

#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"

namespace vergence::io {
namespace {

using nlohmann::json;

double Number(const json& j, const std::string& source, const std::string& path) {
  Require(j.is_number(), "expected a number, got " + std::string(j.type_name()), source, 0, path);
  const double v = j.get<double>();
  Require(std::isfinite(v), "expected a finite number", source, 0, path);
  return v;
}

Eigen::Matrix3d Matrix3(const json& j, const std::string& source, const std::string& path) {
  Require(j.is_array() && j.size() == 3, "expected a 3x3 array of rows [[..],[..],[..]]", source, 0,
          path);
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    const std::string rp = path + "[" + std::to_string(r) + "]";
    Require(j[r].is_array() && j[r].size() == 3, "expected a row of 3 numbers", source, 0, rp);
    for (int c = 0; c < 3; ++c)
      m(r, c) = Number(j[r][c], source, rp + "[" + std::to_string(c) + "]");
  }
  return m;
}

Eigen::Vector3d Vector3(const json& j, const std::string& source, const std::string& path) {
  Require(j.is_array() && j.size() == 3, "expected an array of 3 numbers [x, y, z]", source, 0,
          path);
  return {Number(j[0], source, path + "[0]"), Number(j[1], source, path + "[1]"),
          Number(j[2], source, path + "[2]")};
}

}  // namespace

geometry::Rig RigFromJson(const json& doc, const std::string& source) {
  Require(doc.is_object(), "expected a JSON object with \"format\": \"vergence.rig/1\"", source);
  Require(doc.contains("format"), "missing \"format\" (expected \"vergence.rig/1\")", source, 0,
          "format");
  Require(doc["format"].is_string() && doc["format"].get<std::string>() == kRigFormat,
          "expected \"vergence.rig/1\", got " + doc["format"].dump(), source, 0, "format");
  if (doc.contains("units")) {
    Require(doc["units"] == "m", "only \"m\" (metres) is supported, got " + doc["units"].dump(),
            source, 0, "units");
  }
  Require(doc.contains("cameras") && doc["cameras"].is_array(),
          "missing \"cameras\" (expected an array of cameras)", source, 0, "cameras");
  geometry::Rig rig;
  const json& cams = doc["cameras"];
  for (size_t i = 0; i < cams.size(); ++i) {
    const std::string p = "cameras[" + std::to_string(i) + "]";
    const json& jc = cams[i];
    Require(jc.is_object(), "expected a camera object", source, 0, p);
    geometry::Camera cam;
    if (jc.contains("name")) {
      Require(jc["name"].is_string(), "expected a string", source, 0, p + ".name");
      cam.name = jc["name"].get<std::string>();
    } else {
      cam.name = "cam" + std::to_string(i + 1);
    }
    if (jc.contains("K")) {
      cam.K = Matrix3(jc["K"], source, p + ".K");
      cam.has_intrinsics = true;
    }
    if (jc.contains("distortion")) {
      const json& d = jc["distortion"];
      Require(d.is_array() && (d.size() == 4 || d.size() == 5 || d.size() == 8),
              "expected 4, 5 or 8 numbers in OpenCV order (k1, k2, p1, p2[, k3[, k4, k5, k6]])",
              source, 0, p + ".distortion");
      for (size_t k = 0; k < d.size(); ++k) {
        cam.distortion.push_back(
            Number(d[k], source, p + ".distortion[" + std::to_string(k) + "]"));
      }
      bool all_zero = true;
      for (double v : cam.distortion) all_zero = all_zero && v == 0.0;
      if (all_zero) cam.distortion.clear();
    }
    if (jc.contains("image_size")) {
      const json& s = jc["image_size"];
      Require(s.is_array() && s.size() == 2, "expected [width, height]", source, 0,
              p + ".image_size");
      const double w = Number(s[0], source, p + ".image_size[0]");
      const double h = Number(s[1], source, p + ".image_size[1]");
      Require(w >= 1 && h >= 1 && w == std::floor(w) && h == std::floor(h),
              "expected positive whole numbers of pixels", source, 0, p + ".image_size");
      cam.width = static_cast<int>(w);
      cam.height = static_cast<int>(h);
    }
    const bool has_r = jc.contains("R"), has_c = jc.contains("c");
    Require(has_r == has_c,
            std::string("has ") + (has_r ? "\"R\" but no \"c\"" : "\"c\" but no \"R\"") +
                " (give both for a posed camera, neither for intrinsics only)",
            source, 0, p);
    if (has_r) {
      cam.R = Matrix3(jc["R"], source, p + ".R");
      cam.c = Vector3(jc["c"], source, p + ".c");
      cam.has_extrinsics = true;
    }
    rig.cameras.push_back(std::move(cam));
  }
  return rig;
}

bool IsVergenceRigText(const std::string& path, const std::string& text) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) return true;  // the JSON error
  const bool opencv =
      text.find("opencv-matrix") != std::string::npos && text.find(kRigFormat) == std::string::npos;
  const size_t dot = path.rfind('.');
  if (dot != std::string::npos && path.compare(dot, std::string::npos, ".json") == 0) {
    return !opencv;
  }
  size_t b = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  b = text.find_first_not_of(" \t\r\n", b);
  return b != std::string::npos && text[b] == '{' && !opencv;
}

RigFile ParseVergenceRig(const std::string& path, const std::string& text,
                         const geometry::RigCheckOptions& check) {
  RigFile out;
  out.path = path;
  out.document = ParseJson(text, path);
  out.rig = RigFromJson(out.document, path);
  geometry::ValidateRig(out.rig, path, check);
  return out;
}

RigFile ReadVergenceRig(const std::string& path, const geometry::RigCheckOptions& check) {
  const std::string text = ReadFile(path);
  Require(IsVergenceRigText(path, text),
          "not a vergence.rig/1 JSON document (a rig of another tool is read through the rig "
          "loader, which knows OpenCV, ROS, Kalibr, easy_handeye2, MoveIt, tf and URDF files)",
          path);
  return ParseVergenceRig(path, text, check);
}

json RigToJson(const geometry::Rig& rig, const json* base) {
  json doc = base ? *base : json::object();
  doc["format"] = kRigFormat;
  doc["units"] = "m";
  json cams = json::array();
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const geometry::Camera& cam = rig.cameras[i];
    json jc = (base && base->contains("cameras") && (*base)["cameras"].is_array() &&
               i < (*base)["cameras"].size() && (*base)["cameras"][i].is_object())
                  ? (*base)["cameras"][i]
                  : json::object();
    jc["name"] = cam.name;
    if (cam.width > 0) jc["image_size"] = {cam.width, cam.height};
    auto m3 = [](const Eigen::Matrix3d& m) {
      json a = json::array();
      for (int r = 0; r < 3; ++r) a.push_back({m(r, 0), m(r, 1), m(r, 2)});
      return a;
    };
    if (cam.has_intrinsics) jc["K"] = m3(cam.K);
    if (!cam.distortion.empty()) {
      jc["distortion"] = cam.distortion;
    } else if (cam.has_intrinsics) {
      jc["distortion"] = {0.0, 0.0, 0.0, 0.0, 0.0};
    }
    if (cam.has_extrinsics) {
      jc["R"] = m3(cam.R);
      jc["c"] = {cam.c.x(), cam.c.y(), cam.c.z()};
    } else {
      jc.erase("R");
      jc.erase("c");
    }
    cams.push_back(jc);
  }
  doc["cameras"] = cams;
  return doc;
}

void WriteRig(const std::string& path, const geometry::Rig& rig, const json* base) {
  WriteFileAtomic(path, RigToJson(rig, base).dump(1) + "\n");
}

}  // namespace vergence::io
