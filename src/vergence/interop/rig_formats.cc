#include "vergence/interop/rig_formats.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "vergence/interop/internal.h"
#include "vergence/io/json_text.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/grid.h"
#include "vergence/util/suggest.h"

namespace vergence::interop {
namespace {

using internal::Pose;

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string Extension(const std::string& path) {
  return Lower(std::filesystem::path(path).extension().string());
}

bool Contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

// The first characters of a text without a UTF-8 byte-order mark and leading blanks.
std::string Start(const std::string& text) {
  size_t b = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  b = text.find_first_not_of(" \t\r\n", b);
  return b == std::string::npos ? "" : text.substr(b, 256);
}

// A YAML document's top-level keys (without parsing it twice when it is not YAML).
std::set<std::string> TopKeys(const std::string& text) {
  std::set<std::string> keys;
  try {
    const YAML::Node n = YAML::Load(text);
    if (n.IsMap()) {
      for (auto it = n.begin(); it != n.end(); ++it) keys.insert(it->first.as<std::string>(""));
    }
  } catch (const YAML::Exception&) {
  }
  return keys;
}

}  // namespace

const std::vector<std::string>& FormatNames() {
  static const std::vector<std::string> names = {"vergence",      "opencv", "ros", "kalibr",
                                                 "easy_handeye2", "moveit", "tf",  "urdf"};
  return names;
}

std::string FormatName(RigFormat format) { return FormatNames()[static_cast<size_t>(format)]; }

RigFormat ParseFormat(const std::string& name, const std::string& what) {
  return static_cast<RigFormat>(util::ParseChoice(what, name, FormatNames()));
}

CameraFrame ParseCameraFrame(const std::string& name) {
  return static_cast<CameraFrame>(
      util::ParseChoice("camera-frame", name, {"auto", "optical", "body"}));
}

std::optional<RigFormat> FormatFromName(const std::string& path) {
  const std::string ext = Extension(path);
  if (ext == ".json") return RigFormat::kVergence;
  if (ext == ".xml") return RigFormat::kOpenCv;
  if (ext == ".calib") return RigFormat::kEasyHandeye2;
  if (ext == ".launch") return RigFormat::kMoveit;
  if (ext == ".urdf" || ext == ".xacro") return RigFormat::kUrdf;
  return std::nullopt;
}

RigFormat DetectFormat(const std::string& path, const std::string& text) {
  const std::string start = Start(text);
  if (start.empty()) throw InputError(Where(path) + "the file is empty: expected a rig");
  // vergence.rig/1 by the rule the rig loader uses; other JSON is FileStorage's.
  if (io::IsVergenceRigText(path, text)) return RigFormat::kVergence;
  if (start[0] == '{') return RigFormat::kOpenCv;
  if (start.rfind("%YAML", 0) == 0 || Contains(text, "!!opencv-matrix") ||
      Contains(start, "<opencv_storage>")) {
    return RigFormat::kOpenCv;
  }
  if (start[0] == '<') {
    if (Contains(text, "<launch")) return RigFormat::kMoveit;
    if (Contains(text, "<robot") || Contains(text, "<joint")) return RigFormat::kUrdf;
    if (Contains(text, "opencv_storage")) return RigFormat::kOpenCv;
    throw InputError(Where(path) +
                     "an XML file that is none of the rig formats vergence reads (OpenCV "
                     "<opencv_storage>, a MoveIt <launch> file, URDF <robot> or <joint>)");
  }
  // The YAML formats by their top-level keys before the tf word, which a name inside them may
  // hold (a frame or topic called "..._static_transform_publisher"); command lines and launch
  // files are no YAML mapping.
  const std::set<std::string> keys = TopKeys(text);
  if (keys.count("cam0")) return RigFormat::kKalibr;
  if (keys.count("camera_matrix") &&
      (keys.count("distortion_model") || keys.count("projection_matrix") ||
       keys.count("image_width"))) {
    return RigFormat::kRos;
  }
  if (keys.count("transform") || keys.count("transformation")) return RigFormat::kEasyHandeye2;
  if (Contains(text, "static_transform_publisher")) return RigFormat::kTf;
  if (Extension(path) == ".calib") return RigFormat::kEasyHandeye2;
  throw InputError(
      Where(path) +
      "not a rig format vergence knows: expected vergence.rig/1 JSON, an OpenCV FileStorage file "
      "(%YAML:1.0 / !!opencv-matrix, XML, JSON), a ROS camera_info YAML (camera_matrix, "
      "distortion_model), a Kalibr camchain (cam0: ...), an easy_handeye2 .calib (parameters, "
      "transform), a MoveIt <launch> file, static_transform_publisher lines or a URDF; say "
      "which with " +
      Param("from"));
}

namespace {

// The reader of each format.
ReadResult ParseAs(const std::string& path, const std::string& text, RigFormat format,
                   const ReadOptions& options) {
  using namespace internal;
  switch (format) {
    case RigFormat::kVergence: {
      ReadResult r;
      r.document = io::ParseJson(text, path);
      r.rig = io::RigFromJson(r.document, path);
      return r;
    }
    case RigFormat::kOpenCv:
      return ReadOpenCv(path, text);
    case RigFormat::kRos:
      return ReadRos(path, text);
    case RigFormat::kKalibr:
      return ReadKalibr(path, text);
    case RigFormat::kEasyHandeye2:
      return ReadEasyHandeye(path, text, options);
    case RigFormat::kMoveit:
      return ReadMoveit(path, text, options);
    case RigFormat::kTf:
      return ReadTf(path, text, options);
    case RigFormat::kUrdf:
      return ReadUrdf(path, text, options);
  }
  throw InternalError("unknown rig format");
}

}  // namespace

ReadResult ParseRig(const std::string& path, const std::string& text, RigFormat format,
                    const ReadOptions& options) {
  ReadResult r = ParseAs(path, text, format, options);
  r.format = format;
  return r;
}

ReadResult ReadRigFile(const std::string& path, std::optional<RigFormat> format,
                       const ReadOptions& options) {
  std::string text = ReadFile(path);
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
  return ParseRig(path, text, format ? *format : DetectFormat(path, text), options);
}

namespace {

// The files of `rig` in `format` (no placeholder in `path` left to expand).
void RenderFiles(const geometry::Rig& rig, RigFormat format, const std::string& path,
                 const WriteOptions& o, Rendered* r) {
  using namespace internal;
  switch (format) {
    case RigFormat::kVergence:
      r->files.push_back({path, io::RigToJson(rig, o.vergence_document).dump(1) + "\n"});
      return;
    case RigFormat::kOpenCv: {
      const Rendered cv = WriteOpenCv(rig, path);
      r->files.insert(r->files.end(), cv.files.begin(), cv.files.end());
      return;
    }
    case RigFormat::kRos:
      VERGENCE_CHECK(rig.cameras.size() == 1, "ros: one camera a file");
      r->files.push_back({path, WriteRosCamera(rig.cameras[0], &r->warnings)});
      return;
    case RigFormat::kEasyHandeye2:
      VERGENCE_CHECK(rig.cameras.size() == 1, "easy_handeye2: one camera a file");
      r->files.push_back({path, WriteEasyHandeye(rig.cameras[0], o)});
      return;
    case RigFormat::kKalibr:
      r->files.push_back({path, WriteKalibr(rig, &r->warnings)});
      return;
    case RigFormat::kMoveit:
      r->files.push_back({path, WriteMoveit(rig, o)});
      return;
    case RigFormat::kTf:
      r->files.push_back({path, WriteTf(rig, o)});
      return;
    case RigFormat::kUrdf:
      r->files.push_back({path, WriteUrdf(rig, o)});
      return;
  }
  throw InternalError("unhandled rig format");
}

}  // namespace

Rendered RenderRig(const geometry::Rig& rig, RigFormat format, const std::string& path,
                   const WriteOptions& options) {
  Require(!rig.cameras.empty(), "the rig has no camera", path);
  WriteOptions o = options;
  if (o.camera_frame == CameraFrame::kAuto) o.camera_frame = CameraFrame::kOptical;
  Rendered r;
  if (Contains(path, "{camera}")) {  // one file per camera
    o.vergence_document = nullptr;
    for (const geometry::Camera& cam : rig.cameras) {
      std::string p = path;
      for (size_t at; (at = p.find("{camera}")) != std::string::npos;) p.replace(at, 8, cam.name);
      geometry::Rig one;
      one.cameras = {cam};
      RenderFiles(one, format, p, o, &r);
    }
  } else {
    Require(rig.cameras.size() == 1 ||
                (format != RigFormat::kRos && format != RigFormat::kEasyHandeye2),
            FormatName(format) + " holds one camera a file and the rig has " +
                std::to_string(rig.cameras.size()) +
                ": put {camera} in the output name (one file per camera) or pick one with " +
                Param("cameras"),
            path);
    RenderFiles(rig, format, path, o, &r);
  }
  // What the format cannot hold, said once.
  const bool poses = format != RigFormat::kRos;
  const bool intrinsics = format == RigFormat::kVergence || format == RigFormat::kOpenCv ||
                          format == RigFormat::kRos || format == RigFormat::kKalibr;
  bool lost_pose = false, lost_intrinsics = false;
  for (const geometry::Camera& c : rig.cameras) {
    lost_pose = lost_pose || (!poses && c.has_extrinsics);
    lost_intrinsics = lost_intrinsics || (!intrinsics && c.has_intrinsics);
  }
  if (lost_pose) {
    r.warnings.push_back(FormatName(format) +
                         " holds no camera pose: the poses are not written (write them as tf, "
                         "urdf, easy_handeye2 or moveit too)");
  }
  if (lost_intrinsics) {
    r.warnings.push_back(FormatName(format) +
                         " holds no intrinsics: K, distortion and image size are not written "
                         "(write them as ros or opencv too)");
  }
  return r;
}

geometry::Rig PlaceInWorld(const geometry::Rig& chain, const geometry::Rig& world,
                           const std::string& world_source) {
  using namespace internal;
  Require(!chain.cameras.empty(), "the rig to place has no camera", world_source);
  const geometry::Camera* anchor = nullptr;
  for (const geometry::Camera& c : world.cameras) {
    if (c.has_extrinsics && c.name == chain.cameras[0].name) anchor = &c;
  }
  for (const geometry::Camera& c : world.cameras) {
    if (anchor == nullptr && c.has_extrinsics) anchor = &c;
  }
  Require(anchor != nullptr,
          "has no camera with a pose to place the rig by (" + Param("world") + ")", world_source);
  const geometry::Camera& first = chain.cameras[0];
  // T_world_chain = T_world_first (from --world) * T_first_chain.
  const Pose chain_from_first = first.has_extrinsics ? WorldFromCamera(first) : Pose{};
  const Pose world_from_chain = WorldFromCamera(*anchor) * chain_from_first.Inverse();
  geometry::Rig out = chain;
  for (size_t i = 0; i < out.cameras.size(); ++i) {
    geometry::Camera& c = out.cameras[i];
    if (!c.has_extrinsics && i > 0) continue;
    const Pose chain_from_cam = c.has_extrinsics ? WorldFromCamera(c) : Pose{};
    SetWorldFromCamera(&c, world_from_chain * chain_from_cam);
  }
  return out;
}

geometry::Rig RigOfPose(const std::string& text, const std::string& what) {
  const std::vector<double> v = ParseDoubleList(text, what, 7);
  geometry::Camera c;
  c.name = "world";
  internal::SetWorldFromCamera(
      &c, {internal::RotationFromQuaternion(v[3], v[4], v[5], v[6], what + " (x,y,z,qx,qy,qz,qw)"),
           {v[0], v[1], v[2]}});
  geometry::Rig r;
  r.cameras = {c};
  return r;
}

geometry::Rig MergeRigs(const std::vector<geometry::Rig>& rigs,
                        const std::vector<std::string>& sources) {
  geometry::Rig out;
  std::vector<std::string> from;
  for (size_t r = 0; r < rigs.size(); ++r) {
    for (const geometry::Camera& c : rigs[r].cameras) {
      for (size_t k = 0; k < out.cameras.size(); ++k) {
        Require(out.cameras[k].name != c.name,
                "camera '" + c.name + "' is in " + from[k] + " and in " + sources[r] +
                    ": a merged rig needs distinct names (one camera's intrinsics and pose from "
                    "two files: vergence convert with the intrinsics and the world pose)",
                sources[r]);
      }
      out.cameras.push_back(c);
      from.push_back(sources[r]);
    }
  }
  return out;
}

geometry::Rig PickCameras(const geometry::Rig& rig, const std::string& names,
                          const std::string& source) {
  geometry::Rig out;
  std::vector<std::string> known;
  for (const geometry::Camera& c : rig.cameras) known.push_back(c.name);
  size_t b = 0;
  while (b <= names.size()) {
    size_t e = names.find(',', b);
    if (e == std::string::npos) e = names.size();
    const std::string key = names.substr(b, e - b);
    const int i = geometry::FindCamera(rig, key);
    Require(i >= 0,
            "no camera '" + key + "' (the rig has " + util::OneOf(known) + ")" +
                util::DidYouMean(key, known),
            source, 0, Param("cameras"));
    out.cameras.push_back(rig.cameras[i]);
    b = e + 1;
  }
  return out;
}

}  // namespace vergence::interop

// The entry io::ReadRig loads (util/library.h) for a rig file that is not vergence.rig/1.
extern "C" void vergence_interop_read_rig(const std::string& path, const std::string& text,
                                          vergence::geometry::Rig* rig, std::string* format,
                                          std::vector<std::string>* warnings) {
  using namespace vergence::interop;
  ReadResult r = ParseRig(path, text, DetectFormat(path, text));
  *format = FormatName(r.format);
  *rig = std::move(r.rig);
  *warnings = std::move(r.warnings);
}
