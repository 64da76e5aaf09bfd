#include "vergence/recording/import.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>

#include "vergence/io/csv.h"
#include "vergence/recording/container.h"
#include "vergence/recording/image_folder.h"
#include "vergence/recording/image_out.h"
#include "vergence/recording/import_folder.h"
#include "vergence/recording/ros1_bag.h"
#include "vergence/recording/tf_tree.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/format.h"
#include "vergence/util/statistics.h"
#include "vergence/util/suggest.h"

namespace vergence::recording {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr std::int64_t kNoTime = std::numeric_limits<std::int64_t>::min();

struct ImageRecord {
  std::int64_t stamp_ns = 0;
  std::int64_t log_ns = 0;
  std::string file;  // in the temporary folder, relative to it
  std::string ext;
};

struct CameraState {
  CameraSpec spec;
  int image_index = -1, info_index = -1;
  std::optional<CameraInfo> info;
  std::string info_where;
  std::vector<ImageRecord> images;  // in the window, every Nth
  int read = 0, outside_window = 0, skipped_every = 0, in_window = 0;
  int outside_robot = 0, beyond_gap = 0, kept = 0;
  std::vector<double> log_minus_stamp;  // s
  std::int64_t last_stamp = kNoTime;
  std::string last_where;
};

struct Collected {
  std::string kind;
  TfTree tree;
  std::string base, tool;  // the frames the path joins
  std::string robot_source;
  std::vector<CameraState> cameras;
  json topics = json::array();
  std::vector<std::string> ignored;
  std::vector<Notice> notices;
  std::int64_t first_time_ns = kNoTime;
};

std::string TopicList(const std::vector<Topic>& topics) {
  std::string out;
  for (const Topic& t : topics) out += (out.empty() ? "" : ", ") + t.name + " (" + t.type + ")";
  return out.empty() ? "none" : out;
}

int FindTopic(const std::vector<Topic>& topics, const std::string& name, const std::string& field,
              const std::string& source) {
  std::vector<std::string> names;
  for (size_t i = 0; i < topics.size(); ++i) {
    if (topics[i].name == name) return static_cast<int>(i);
    names.push_back(topics[i].name);
  }
  throw InputError(source + ": " + field + ": no topic '" + name + "' in the recording" +
                   util::DidYouMean(name, names) + "; its topics: " + TopicList(topics));
}

void RequireKind(const Topic& topic, std::initializer_list<MessageKind> kinds,
                 const std::string& field, const std::string& expected, const std::string& source) {
  const MessageKind k = KindOfType(topic.type);
  for (MessageKind ok : kinds) {
    if (k == ok) return;
  }
  throw InputError(source + ": " + field + ": topic '" + topic.name + "' has type '" + topic.type +
                   "', expected " + expected);
}

RigidPose ToPose(const Transform& t) {
  RigidPose p;
  p.translation = Eigen::Vector3d(t.translation[0], t.translation[1], t.translation[2]);
  p.rotation = Eigen::Quaterniond(t.rotation[0], t.rotation[1], t.rotation[2], t.rotation[3]);
  return p;
}

bool IsStaticTfTopic(const std::string& name) {
  return name == "/tf_static" || name == "tf_static" ||
         (name.size() > 10 && name.substr(name.size() - 10) == "/tf_static");
}

std::string Where(const std::string& source, const Topic& topic, std::uint64_t offset) {
  return source + ": topic '" + topic.name + "' at byte offset " + std::to_string(offset);
}

// An image stamp after the previous one of its camera's topic, or InputError.
void CheckImageStamp(CameraState* cam, std::int64_t stamp, const std::string& where) {
  if (cam->last_stamp != kNoTime && stamp < cam->last_stamp) {
    throw InputError(where + ": image stamps go backwards: header.stamp " + std::to_string(stamp) +
                     " ns is before the previous image's " + std::to_string(cam->last_stamp) +
                     " ns (" + cam->last_where + "); expected non-decreasing header stamps");
  }
  cam->last_stamp = stamp;
  cam->last_where = where;
}

// Whether the image at `log_ns` is in the window and is the Nth: counts it either way.
bool Admit(CameraState* cam, std::int64_t log_ns, std::int64_t first_ns, const ImportOptions& o) {
  ++cam->read;
  const double rel = 1e-9 * static_cast<double>(log_ns - first_ns);
  if ((o.start && rel < *o.start) || (o.end && rel > *o.end)) {
    ++cam->outside_window;
    return false;
  }
  const bool keep = cam->in_window % o.every == 0;
  ++cam->in_window;
  if (!keep) ++cam->skipped_every;
  return keep;
}

std::string TempImageName(const CameraState& cam, size_t k, const std::string& ext) {
  return "images/" + cam.spec.name + "/_" + std::to_string(k) + "." + ext;
}

// What import does with each topic of a recording.
enum class Role { kIgnored, kImage, kInfo, kTf, kTfStatic, kPose };

struct Roles {
  std::vector<Role> role;
  std::vector<int> camera_of;  // the camera of an image or camera_info topic, else -1
};

// The cameras (named with --camera-like specs, or one per image topic) and their topics.
void AssignCameras(const std::vector<Topic>& topics, const std::string& input,
                   const ImportOptions& o, const ImportFolderWriter& tmp, Collected* c,
                   Roles* roles) {
  std::vector<Role>& role = roles->role;
  std::vector<int>& camera_of = roles->camera_of;
  std::vector<CameraSpec> specs = o.cameras;
  if (specs.empty()) {
    for (const Topic& t : topics) {
      const MessageKind k = KindOfType(t.type);
      if (k == MessageKind::kImage || k == MessageKind::kCompressedImage) {
        specs.push_back({CameraNameForTopic(t.name), t.name, ""});
      }
    }
    Require(!specs.empty(),
            "no image topics (sensor_msgs Image or CompressedImage) in the recording; its "
            "topics: " +
                TopicList(topics),
            input);
    std::sort(specs.begin(), specs.end(),
              [](const CameraSpec& a, const CameraSpec& b) { return a.name < b.name; });
  }
  for (size_t i = 0; i < specs.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      Require(specs[i].name != specs[j].name,
              "cameras: two image topics give the camera name '" + specs[i].name + "' (" +
                  specs[j].image_topic + ", " + specs[i].image_topic +
                  "): name the cameras explicitly",
              input);
    }
    CameraState cam;
    cam.spec = specs[i];
    cam.image_index =
        FindTopic(topics, cam.spec.image_topic, "camera '" + cam.spec.name + "'", input);
    RequireKind(topics[cam.image_index], {MessageKind::kImage, MessageKind::kCompressedImage},
                "camera '" + cam.spec.name + "'", "sensor_msgs Image or CompressedImage", input);
    if (!cam.spec.info_topic.empty()) {
      cam.info_index =
          FindTopic(topics, cam.spec.info_topic, "camera '" + cam.spec.name + "' info", input);
    } else {
      const std::string beside = InfoTopicBeside(cam.spec.image_topic);
      for (size_t t = 0; t < topics.size(); ++t) {
        if (topics[t].name == beside) cam.info_index = static_cast<int>(t);
      }
      if (cam.info_index >= 0) cam.spec.info_topic = beside;
    }
    if (cam.info_index >= 0) {
      RequireKind(topics[cam.info_index], {MessageKind::kCameraInfo},
                  "camera '" + cam.spec.name + "' info", "sensor_msgs CameraInfo", input);
      role[cam.info_index] = Role::kInfo;
      camera_of[cam.info_index] = static_cast<int>(i);
    }
    role[cam.image_index] = Role::kImage;
    camera_of[cam.image_index] = static_cast<int>(i);
    fs::create_directories(tmp / ("images/" + cam.spec.name));
    c->cameras.push_back(cam);
  }
}

// Where the tool pose comes from: a pose topic, or the transform topics.
void AssignRobot(const std::vector<Topic>& topics, const std::string& input, const ImportOptions& o,
                 Collected* c, Roles* roles) {
  std::vector<Role>& role = roles->role;
  if (!o.pose_topic.empty()) {
    const int p = FindTopic(topics, o.pose_topic, Param("pose_topic"), input);
    RequireKind(topics[p], {MessageKind::kPoseStamped, MessageKind::kTransformStamped},
                Param("pose_topic"), "geometry_msgs PoseStamped or TransformStamped", input);
    role[p] = Role::kPose;
    c->robot_source = "pose_topic " + o.pose_topic;
    c->base = "base";
    c->tool = "tool";
  } else {
    bool any = false;
    for (size_t t = 0; t < topics.size(); ++t) {
      if (KindOfType(topics[t].type) != MessageKind::kTfMessage) continue;
      role[t] = IsStaticTfTopic(topics[t].name) ? Role::kTfStatic : Role::kTf;
      any = true;
    }
    Require(any,
            "no transform topic (tf2_msgs TFMessage on /tf, /tf_static) for the tool pose, and "
            "no " +
                Param("pose_topic") + "; the recording's topics: " + TopicList(topics),
            input);
    c->robot_source = "tf";
    c->base = o.base_frame;
    c->tool = o.tool_frame;
  }
}

// A PoseStamped or TransformStamped of the pose topic, as the base-to-tool edge.
void AddPose(const TopicDecoder& dec, const Message& m, const std::string& where, Collected* c) {
  std::int64_t stamp = 0;
  Transform pose;
  if (dec.kind() == MessageKind::kPoseStamped) {
    const PoseStamped p = dec.DecodePoseStamped(m.data);
    stamp = p.header.stamp.Nanoseconds();
    pose = p.pose;
  } else {
    const TransformStamped p = dec.DecodeTransformStamped(m.data);
    stamp = p.header.stamp.Nanoseconds();
    pose = p.transform;
  }
  c->tree.Add(c->base, c->tool, stamp, ToPose(pose), false, where);
}

// An image of camera `cam`: written to its temporary file (raw images as PNG, compressed ones as
// they are) unless the time window or --every leaves it out.
void AddImage(const TopicDecoder& dec, const Message& m, const std::string& where,
              const ImportOptions& o, const ImportFolderWriter& tmp, std::int64_t first_time_ns,
              CameraState* cam_ptr) {
  CameraState& cam = *cam_ptr;
  ImageRecord rec_img;
  rec_img.log_ns = m.log_time_ns;
  std::string_view bytes;
  std::vector<std::uint8_t> png;
  if (dec.kind() == MessageKind::kImage) {
    const Image im = dec.DecodeImage(m.data);
    rec_img.stamp_ns = im.header.stamp.Nanoseconds();
    CheckImageStamp(&cam, rec_img.stamp_ns, where);
    if (!Admit(&cam, m.log_time_ns, first_time_ns, o)) return;
    png = RawImageToPng(im, where);
    bytes = std::string_view(reinterpret_cast<const char*>(png.data()), png.size());
    rec_img.ext = "png";
  } else {
    const CompressedImage im = dec.DecodeCompressedImage(m.data);
    rec_img.stamp_ns = im.header.stamp.Nanoseconds();
    CheckImageStamp(&cam, rec_img.stamp_ns, where);
    if (!Admit(&cam, m.log_time_ns, first_time_ns, o)) return;
    rec_img.ext = CompressedImageExtension(im, where);
    bytes = im.data;
  }
  cam.log_minus_stamp.push_back(1e-9 * static_cast<double>(rec_img.log_ns - rec_img.stamp_ns));
  rec_img.file = TempImageName(cam, cam.images.size(), rec_img.ext);
  tmp.WriteFile(rec_img.file, bytes);
  cam.images.push_back(rec_img);
}

// One message of a topic import uses.
void AddMessage(const TopicDecoder& dec, Role r, int camera, const Message& m,
                const std::string& where, const ImportOptions& o, const ImportFolderWriter& tmp,
                Collected* c) {
  switch (r) {
    case Role::kTf:
    case Role::kTfStatic:
      for (const TransformStamped& ts : dec.DecodeTfMessage(m.data)) {
        c->tree.Add(ts.header.frame_id, ts.child_frame_id, ts.header.stamp.Nanoseconds(),
                    ToPose(ts.transform), r == Role::kTfStatic, where);
      }
      break;
    case Role::kPose:
      AddPose(dec, m, where, c);
      break;
    case Role::kInfo: {
      CameraState& cam = c->cameras[camera];
      if (!cam.info) {
        cam.info = dec.DecodeCameraInfo(m.data);
        cam.info_where = where;
      }
      break;
    }
    case Role::kImage:
      AddImage(dec, m, where, o, tmp, c->first_time_ns, &c->cameras[camera]);
      break;
    case Role::kIgnored:
      break;
  }
}

void ReadContainer(const std::string& input, const ImportOptions& o, const ImportFolderWriter& tmp,
                   Collected* c) {
  std::unique_ptr<Container> rec = OpenContainer(input, {o.allow_truncated});
  c->kind = rec->Kind();
  const std::vector<Topic>& topics = rec->Topics();
  Roles roles{std::vector<Role>(topics.size(), Role::kIgnored),
              std::vector<int>(topics.size(), -1)};
  AssignCameras(topics, input, o, tmp, c, &roles);
  AssignRobot(topics, input, o, c, &roles);
  std::map<int, TopicDecoder> decoders;
  for (size_t t = 0; t < topics.size(); ++t) {
    if (roles.role[t] != Role::kIgnored) {
      decoders.emplace(static_cast<int>(t), TopicDecoder(topics[t]));
    }
  }
  std::vector<std::uint64_t> counts(topics.size(), 0);
  Message m;
  while (rec->Next(&m)) {
    VERGENCE_CHECK(m.topic >= 0 && m.topic < static_cast<int>(topics.size()),
                   "a reader returned a message of an unknown topic");
    ++counts[m.topic];
    if (c->first_time_ns == kNoTime) c->first_time_ns = m.log_time_ns;
    const Role r = roles.role[m.topic];
    if (r == Role::kIgnored) continue;
    AddMessage(decoders.at(m.topic), r, roles.camera_of[m.topic], m,
               Where(input, topics[m.topic], m.offset), o, tmp, c);
  }
  c->notices = rec->Notices();
  for (size_t t = 0; t < topics.size(); ++t) {
    static const char* kRole[] = {"ignored", "image", "camera_info", "tf", "tf_static", "pose"};
    c->topics.push_back({{"name", topics[t].name},
                         {"type", topics[t].type},
                         {"messages", counts[t]},
                         {"use", kRole[static_cast<int>(roles.role[t])]}});
    if (roles.role[t] == Role::kIgnored) c->ignored.push_back(topics[t].name);
  }
}

void ReadFolder(const std::string& input, const ImportOptions& o, const ImportFolderWriter& tmp,
                Collected* c) {
  c->kind = "image-folder";
  const ImageFolder folder = ReadImageFolder(input);
  c->base = o.base_frame.empty() ? "base" : o.base_frame;
  c->tool = o.tool_frame.empty() ? "tool" : o.tool_frame;
  if (c->base == c->tool) c->tool += "_";
  c->robot_source = "poses.csv";
  const std::string poses = (fs::path(input) / "poses.csv").string();
  for (const FolderPose& p : folder.poses) {
    c->tree.Add(c->base, c->tool, p.t_ns, p.pose, false, poses + ":" + std::to_string(p.line));
    c->first_time_ns = c->first_time_ns == kNoTime ? p.t_ns : std::min(c->first_time_ns, p.t_ns);
  }
  for (const FolderImage& im : folder.images)
    c->first_time_ns = std::min(c->first_time_ns, im.t_ns);
  std::vector<std::string> names = folder.cameras;
  std::vector<CameraSpec> specs = o.cameras;
  if (specs.empty()) {
    for (const std::string& n : names) specs.push_back({n, n, ""});
  }
  for (const CameraSpec& spec : specs) {
    Require(
        std::find(names.begin(), names.end(), spec.image_topic) != names.end(),
        "camera '" + spec.name + "': no camera '" + spec.image_topic + "' in the folder" +
            util::DidYouMean(spec.image_topic, names) + "; its cameras: " +
            [&] {
              std::string s;
              for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
              return s;
            }(),
        input);
    CameraState cam;
    cam.spec = spec;
    fs::create_directories(tmp / ("images/" + cam.spec.name));
    for (const FolderImage& im : folder.images) {
      if (im.camera != spec.image_topic) continue;
      CheckImageStamp(&cam, im.t_ns, im.where);
      if (!Admit(&cam, im.t_ns, c->first_time_ns, o)) continue;
      const std::string bytes = ReadFile(im.path);
      CompressedImage ci;
      ci.data = bytes;
      ImageRecord r;
      r.stamp_ns = r.log_ns = im.t_ns;
      r.ext = CompressedImageExtension(ci, im.path);
      r.file = TempImageName(cam, cam.images.size(), r.ext);
      tmp.WriteFile(r.file, bytes);
      cam.images.push_back(r);
    }
    c->cameras.push_back(cam);
  }
  c->topics.push_back({{"name", "poses.csv"},
                       {"type", "poses"},
                       {"messages", folder.poses.size()},
                       {"use", "pose"}});
  for (const std::string& n : names) {
    size_t count = 0;
    for (const FolderImage& im : folder.images) count += im.camera == n;
    bool used = false;
    for (const CameraSpec& s : specs) used = used || s.image_topic == n;
    c->topics.push_back({{"name", n},
                         {"type", "images"},
                         {"messages", count},
                         {"use", used ? "image" : "ignored"}});
    if (!used) c->ignored.push_back(n);
  }
}

json Stats(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  std::vector<double> a;
  for (double x : v) a.push_back(std::abs(x));
  return {{"median", util::Median(v)}, {"max_abs", util::Max(a)}};
}

}  // namespace

CameraSpec ParseCameraSpec(const std::string& text, const std::string& field) {
  const auto eq = text.find('=');
  Require(eq != std::string::npos && eq > 0 && eq + 1 < text.size(),
          field + ": expected NAME=IMAGE_TOPIC[,INFO_TOPIC], got '" + text + "'");
  CameraSpec s;
  s.name = text.substr(0, eq);
  const std::string rest = text.substr(eq + 1);
  const auto comma = rest.find(',');
  s.image_topic = rest.substr(0, comma);
  if (comma != std::string::npos) s.info_topic = rest.substr(comma + 1);
  Require(s.name.find_first_of("/\\,") == std::string::npos && s.name != "." && s.name != "..",
          field + ": a camera name is a file name (no '/', '\\' or ','), got '" + s.name + "'");
  Require(!s.image_topic.empty() && (comma == std::string::npos || !s.info_topic.empty()),
          field + ": expected NAME=IMAGE_TOPIC[,INFO_TOPIC], got '" + text + "'");
  return s;
}

std::string CameraNameForTopic(const std::string& topic) {
  std::vector<std::string> parts;
  std::string cur;
  for (char ch : topic) {
    if (ch == '/') {
      if (!cur.empty()) parts.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) parts.push_back(cur);
  if (parts.empty()) return "camera";
  if (parts.size() == 1) return parts[0];
  std::string name;
  for (size_t i = 0; i + 1 < parts.size(); ++i) name += (i ? "_" : "") + parts[i];
  return name;
}

std::string InfoTopicBeside(const std::string& image_topic) {
  const auto slash = image_topic.rfind('/');
  if (slash == std::string::npos) return "camera_info";
  return image_topic.substr(0, slash) + "/camera_info";
}

void ImportOptions::Check() const {
  Require(every >= 1, "every: must be >= 1, got " + std::to_string(every));
  Require(std::isfinite(max_tf_gap) && max_tf_gap >= 0,
          Param("max_tf_gap") + ": must be a finite number of seconds >= 0");
  Require(!start || !end || *start <= *end, "start: must not be after end");
  for (const CameraSpec& c : cameras) {
    Require(!c.name.empty() && !c.image_topic.empty(), "camera: needs a name and an image topic");
  }
}

std::vector<std::vector<int>> GroupByStamp(const std::vector<int>& camera,
                                           const std::vector<std::int64_t>& stamps,
                                           std::int64_t tolerance_ns) {
  VERGENCE_CHECK(camera.size() == stamps.size(), "one camera per stamp");
  std::vector<int> order(stamps.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return stamps[a] < stamps[b]; });
  std::vector<std::vector<int>> rows;
  for (int i : order) {
    bool joins = !rows.empty() && stamps[i] - stamps[rows.back().front()] < tolerance_ns;
    if (joins) {
      for (int j : rows.back()) joins = joins && camera[j] != camera[i];
    }
    if (joins) {
      rows.back().push_back(i);
    } else {
      rows.push_back({i});
    }
  }
  return rows;
}

json CameraInfoToRigCamera(const CameraInfo& info, const std::string& camera,
                           const std::string& where) {
  const std::string& model = info.distortion_model;
  std::vector<double> d = info.d;
  bool zero = true;
  for (double v : d) zero = zero && v == 0.0;
  if (model == "plumb_bob") {
    Require(d.size() == 5 || zero,
            "camera '" + camera +
                "': plumb_bob distortion needs 5 coefficients (k1, k2, t1, t2, "
                "k3), got " +
                std::to_string(d.size()),
            where);
  } else if (model == "rational_polynomial") {
    Require(d.size() == 8 || zero,
            "camera '" + camera +
                "': rational_polynomial distortion needs 8 coefficients (k1, k2, t1, t2, k3, k4, "
                "k5, k6), got " +
                std::to_string(d.size()),
            where);
  } else if (!(model.empty() && zero)) {
    throw InputError(where + ": camera '" + camera + "': distortion model '" + model +
                     "' is not supported (expected plumb_bob or rational_polynomial" +
                     (model == "equidistant" ? "; equidistant is a fisheye model vergence's "
                                               "camera does not have"
                                             : "") +
                     ")");
  }
  const auto& k = info.k;
  Require(k[0] > 0 && k[4] > 0 && k[8] == 1 && k[3] == 0 && k[6] == 0 && k[7] == 0,
          "camera '" + camera +
              "': K must be [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0 (an uncalibrated camera "
              "publishes zeros)",
          where);
  if (zero) d.assign(5, 0.0);
  json cam = {{"name", camera},
              {"K", {{k[0], k[1], k[2]}, {k[3], k[4], k[5]}, {k[6], k[7], k[8]}}},
              {"distortion", d}};
  if (info.width > 0 && info.height > 0) cam["image_size"] = {info.width, info.height};
  return cam;
}

namespace {

// The images that can be posed (within max_tf_gap of the robot data on both sides), in camera
// order; the others are counted on their camera and their files removed.
struct Posed {
  std::vector<int> cam_of;
  std::vector<std::int64_t> stamps;
  std::vector<const ImageRecord*> recs;
  double worst_gap = 0;
};

Posed PoseImages(const std::vector<TfTree::Step>& path, const ImportOptions& o,
                 const ImportFolderWriter& tmp, Collected* c) {
  Posed p;
  for (size_t k = 0; k < c->cameras.size(); ++k) {
    CameraState& cam = c->cameras[k];
    for (const ImageRecord& r : cam.images) {
      const TfTree::Lookup l = c->tree.At(path, r.stamp_ns, o.max_tf_gap);
      if (!l.pose) {
        ++(l.outside ? cam.outside_robot : cam.beyond_gap);
        fs::remove(tmp / r.file);
        continue;
      }
      p.worst_gap = std::max(p.worst_gap, l.gap_s);
      ++cam.kept;
      p.cam_of.push_back(static_cast<int>(k));
      p.stamps.push_back(r.stamp_ns);
      p.recs.push_back(&r);
    }
  }
  return p;
}

// Refuses an import where no image could be posed, saying how many were read and where the
// robot data lies.
void RequireSomePosed(const std::string& input, const Collected& c,
                      const std::vector<TfTree::Step>& path, const Posed& p,
                      const ImportOptions& o) {
  if (!p.stamps.empty()) return;
  int read = 0, dropped_robot = 0;
  for (const CameraState& cam : c.cameras) {
    read += cam.read;
    dropped_robot += cam.outside_robot + cam.beyond_gap;
  }
  const std::vector<std::int64_t> robot = c.tree.Stamps(path);
  std::string range = robot.empty() ? "no robot samples"
                                    : "robot data from " + std::to_string(robot.front()) + " to " +
                                          std::to_string(robot.back()) + " ns";
  throw InputError(input + ": no image could be posed: " + std::to_string(read) + " images read, " +
                   std::to_string(dropped_robot) + " outside the robot data or further than " +
                   Param("max_tf_gap") + " (" + std::to_string(o.max_tf_gap) + " s) from it (" +
                   range + ")");
}

// Half the shortest median frame period of the cameras: images closer than that are one trigger.
std::int64_t GroupTolerance(const Posed& p, size_t cameras) {
  double period = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < cameras; ++k) {
    std::vector<double> d;
    std::int64_t prev = kNoTime;
    for (size_t i = 0; i < p.stamps.size(); ++i) {
      if (p.cam_of[i] != static_cast<int>(k)) continue;
      if (prev != kNoTime && p.stamps[i] > prev) {
        d.push_back(static_cast<double>(p.stamps[i] - prev));
      }
      prev = p.stamps[i];
    }
    if (!d.empty()) period = std::min(period, util::Median(d));
  }
  return std::isfinite(period) ? static_cast<std::int64_t>(std::floor(0.5 * period)) : 0;
}

// motions.csv (one row per trigger, the tool pose at the row's first stamp, pixels empty) and
// images.csv, with each image renamed to its row's number.
void WriteMotionsAndImages(const std::string& input, const Collected& c,
                           const std::vector<TfTree::Step>& path, const Posed& p,
                           const std::vector<std::vector<int>>& rows, std::int64_t t0,
                           const ImportFolderWriter& tmp) {
  std::vector<std::string> names;
  for (const CameraState& cam : c.cameras) names.push_back(cam.spec.name);
  std::vector<FolderRow> motions;
  std::vector<RowImage> images;
  for (size_t r = 0; r < rows.size(); ++r) {
    const std::int64_t t = p.stamps[rows[r].front()];
    const TfTree::Lookup l = c.tree.At(path, t, std::numeric_limits<double>::infinity());
    VERGENCE_CHECK(l.pose.has_value(), "a row's first image was posed");
    motions.push_back({t, *l.pose});
    std::vector<int> members = rows[r];
    std::sort(members.begin(), members.end(),
              [&](int a, int b) { return p.cam_of[a] < p.cam_of[b]; });
    for (int i : members) {
      const std::string file = ImportFolderWriter::ImageFile(names[p.cam_of[i]], r, p.recs[i]->ext);
      fs::rename(tmp / p.recs[i]->file, tmp / file);
      images.push_back({static_cast<int>(r), p.cam_of[i], p.stamps[i], file});
    }
  }
  tmp.WriteMotions("imported from " + input + " (" + c.kind + ")", c.base, names, motions, images,
                   t0);
}

// robot.csv: the tool pose at the robot data's own stamps; returns the rows written.
int WriteRobotCsv(const Collected& c, const std::vector<TfTree::Step>& path, const ImportOptions& o,
                  std::int64_t t0, const ImportFolderWriter& tmp) {
  std::vector<FolderRow> samples;
  for (std::int64_t t : c.tree.Stamps(path)) {
    const TfTree::Lookup l = c.tree.At(path, t, o.max_tf_gap);
    if (l.pose) samples.push_back({t, *l.pose});
  }
  tmp.WriteRobot(samples, t0);
  return static_cast<int>(samples.size());
}

// intrinsics.json when every camera has its CameraInfo; the names of those without.
std::vector<std::string> WriteIntrinsics(const Collected& c, const ImportFolderWriter& tmp) {
  json rig_cams = json::array();
  std::vector<std::string> no_info;
  for (const CameraState& cam : c.cameras) {
    if (!cam.info) {
      no_info.push_back(cam.spec.name);
      continue;
    }
    rig_cams.push_back(CameraInfoToRigCamera(*cam.info, cam.spec.name, cam.info_where));
  }
  if (no_info.empty()) tmp.WriteIntrinsics(rig_cams);
  return no_info;
}

// import.json's cameras, with the images kept and dropped summed into `kept` and `dropped`.
json CamerasJson(const Collected& c, bool folder, int* kept, int* dropped) {
  json cams = json::array();
  for (size_t k = 0; k < c.cameras.size(); ++k) {
    const CameraState& cam = c.cameras[k];
    *kept += cam.kept;
    *dropped += cam.outside_window + cam.skipped_every + cam.outside_robot + cam.beyond_gap;
    cams.push_back(
        {{"name", cam.spec.name},
         {"column", static_cast<int>(k) + 1},
         {"image_topic", cam.spec.image_topic},
         {"info_topic", cam.spec.info_topic.empty() ? json(nullptr) : json(cam.spec.info_topic)},
         {"intrinsics", cam.info.has_value()},
         {"images_read", cam.read},
         {"images_kept", cam.kept},
         {"dropped",
          {{"outside_window", cam.outside_window},
           {"every", cam.skipped_every},
           {"outside_robot_data", cam.outside_robot},
           {"beyond_max_tf_gap", cam.beyond_gap}}},
         {"log_time_minus_stamp_s", folder ? json(nullptr) : Stats(cam.log_minus_stamp)}});
  }
  return cams;
}

// import.json's robot and time sections.
json RobotJson(const Collected& c, const std::vector<TfTree::Step>& path, const Posed& p,
               int robot_rows, const ImportOptions& o) {
  std::vector<std::string> frames = {c.base};
  for (const TfTree::Step& s : path) {
    const TfTree::Edge& e = c.tree.Edges()[s.edge];
    frames.push_back(s.inverse ? e.parent : e.child);
  }
  return {{"source", c.robot_source},
          {"base_frame", c.base},
          {"tool_frame", c.tool},
          {"path", frames},
          {"samples", robot_rows},
          {"largest_gap_s", c.tree.LargestGap(path)},
          {"largest_gap_used_s", p.worst_gap},
          {"max_tf_gap_s", o.max_tf_gap}};
}

json TimeJson(const Collected& c, const std::vector<TfTree::Step>& path, const Posed& p,
              const std::vector<std::vector<int>>& rows, std::int64_t t0, std::int64_t tolerance) {
  const std::vector<std::int64_t> robot_stamps = c.tree.Stamps(path);
  auto rel = [&](std::int64_t t) { return 1e-9 * static_cast<double>(t - t0); };
  return {{"origin_ns", t0},
          {"first_message_s", rel(c.first_time_ns)},
          {"first_image_s", 0.0},
          {"last_image_s", rel(p.stamps[rows.back().front()])},
          {"robot_first_s", robot_stamps.empty() ? json(nullptr) : json(rel(robot_stamps.front()))},
          {"robot_last_s", robot_stamps.empty() ? json(nullptr) : json(rel(robot_stamps.back()))},
          {"group_tolerance_s", 1e-9 * static_cast<double>(tolerance)}};
}

}  // namespace

ImportSummary ImportRecording(const std::string& input, const std::string& output,
                              const ImportOptions& o) {
  o.Check();
  // "out/" is the folder out: its temporary sibling must not be inside it.
  std::string output_dir = output;
  while (output_dir.size() > 1 && output_dir.back() == '/') output_dir.pop_back();
  Require(fs::exists(input), "the recording does not exist", input);
  const bool folder = IsImageFolder(input);
  if (!folder && o.pose_topic.empty()) {
    Require(!o.base_frame.empty(), "base: the base frame is required (with tf)");
    Require(!o.tool_frame.empty(), "tool: the tool frame is required (with tf)");
  }
  ImportFolderWriter tmp(output_dir);
  Collected c;
  fs::create_directories(tmp / "images");
  if (folder) {
    ReadFolder(input, o, tmp, &c);
  } else {
    ReadContainer(input, o, tmp, &c);
  }
  std::vector<TfTree::Step> path;
  try {
    path = c.tree.Path(c.base, c.tool);
  } catch (const InputError& e) {
    throw InputError(input + ": " + e.what());
  }
  const Posed posed = PoseImages(path, o, tmp, &c);
  RequireSomePosed(input, c, path, posed, o);
  const std::int64_t tolerance = GroupTolerance(posed, c.cameras.size());
  const std::vector<std::vector<int>> rows = GroupByStamp(posed.cam_of, posed.stamps, tolerance);
  const std::int64_t t0 = posed.stamps[rows.front().front()];
  WriteMotionsAndImages(input, c, path, posed, rows, t0, tmp);
  const int robot_rows = WriteRobotCsv(c, path, o, t0, tmp);
  const std::vector<std::string> no_info = WriteIntrinsics(c, tmp);
  const bool intrinsics = no_info.empty();
  int kept = 0, dropped = 0;
  const json cams = CamerasJson(c, folder, &kept, &dropped);
  json notices = json::array();
  for (const Notice& n : c.notices) {
    notices.push_back({{"file", n.file}, {"offset", n.offset}, {"text", n.text}});
  }
  const json report = {{"format", kImportFormat},
                       {"input", {{"path", input}, {"kind", c.kind}}},
                       {"robot", RobotJson(c, path, posed, robot_rows, o)},
                       {"time", TimeJson(c, path, posed, rows, t0, tolerance)},
                       {"options",
                        {{"start_s", o.start ? json(*o.start) : json(nullptr)},
                         {"end_s", o.end ? json(*o.end) : json(nullptr)},
                         {"every", o.every},
                         {"allow_truncated", o.allow_truncated}}},
                       {"topics", c.topics},
                       {"ignored_topics", c.ignored},
                       {"cameras", cams},
                       {"rows", rows.size()},
                       {"images_kept", kept},
                       {"images_dropped", dropped},
                       {"intrinsics", intrinsics ? json("intrinsics.json") : json(nullptr)},
                       {"cameras_without_camera_info", no_info},
                       {"notices", notices}};
  tmp.Commit(report);

  ImportSummary out;
  out.kind = c.kind;
  out.rows = static_cast<int>(rows.size());
  out.images_kept = kept;
  out.images_dropped = dropped;
  out.robot_samples = robot_rows;
  out.intrinsics = intrinsics;
  out.notices = c.notices;
  out.report = report;
  return out;
}

json ImportWithTimeOffset(const std::string& text, const std::string& source,
                          const std::vector<int>& cameras, double offset_s, double std_s,
                          const std::string& mode, const std::string& rig) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(source + ": not JSON (" + e.what() + ")");
  }
  Require(doc.is_object() && doc.value("format", "") == kImportFormat && doc.contains("cameras") &&
              doc["cameras"].is_array(),
          std::string("expected a ") + kImportFormat +
              " document with a 'cameras' array (the import.json of import-recording)",
          source);
  json& cams = doc["cameras"];
  for (int k : cameras) {
    Require(k >= 0 && k < static_cast<int>(cams.size()) && cams[k].is_object(),
            util::Format("cameras: the calibration's camera %d is not one of the %d cameras of "
                         "the import (expected the import the motion log was tracked from)",
                         k + 1, static_cast<int>(cams.size())),
            source);
    cams[k]["time_offset"] = {{"s", offset_s},
                              {"std_s", std::isfinite(std_s) ? json(std_s) : json(nullptr)},
                              {"mode", mode},
                              {"rig", rig}};
  }
  return doc;
}

}  // namespace vergence::recording
