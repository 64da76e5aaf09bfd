// Formats that hold camera poses as tf transforms (parent = robot base, child = the camera's
// frame): easy_handeye2 .calib, MoveIt Calibration launch files, static_transform_publisher
// command lines (`tf`) and URDF joints. Chains (base -> camera_link -> camera_optical_frame)
// are composed; every leaf frame fixed to the base is a camera.
#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "vergence/interop/internal.h"
#include "vergence/util/error.h"

namespace vergence::interop::internal {
namespace {

struct Edge {
  std::string parent, child;
  Pose T;             // T_parent_child
  bool fixed = true;  // URDF: a fixed joint
  std::string where;  // for messages
};

// Which frame names a format carries through its writer and back. Shell words and YAML
// (tf, easy_handeye2) keep ROS names only; XML (URDF, MoveIt launch files) escapes what it
// must (& < > " '), so any printable ASCII word survives (no space: MoveIt's args are
// whitespace-separated; no control byte: XML 1.0 cannot hold it).
enum class FrameNames { kRos, kXml };

void RequireFrameName(const std::string& name, FrameNames rule, const std::string& where) {
  if (rule == FrameNames::kRos) return RequireRosName(name, "frame name", where);
  for (size_t i = 0; i < name.size(); ++i) {
    const auto byte = static_cast<unsigned char>(name[i]);
    if (byte > 0x20 && byte < 0x7f) continue;
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", byte);
    RequireAt(false,
              "frame name '" + name.substr(0, i) + "...' has byte " + hex + " at position " +
                  std::to_string(i + 1) +
                  ": expected printable ASCII without spaces (letters, digits, punctuation)",
              where);
  }
}

// The cameras of a set of transforms: every leaf frame connected to the base by fixed
// transforms, placed in the base frame.
ReadResult CamerasOfTree(const std::vector<Edge>& edges, const ReadOptions& options,
                         const std::string& path, FrameNames names = FrameNames::kRos) {
  std::map<std::string, const Edge*> up;  // child -> its edge
  std::set<std::string> parents, frames;
  for (const Edge& e : edges) {
    RequireFrameName(e.parent, names, e.where);
    RequireFrameName(e.child, names, e.where);
    Require(e.parent != e.child, "frame '" + e.child + "' is its own parent", e.where);
    auto [it, fresh] = up.emplace(e.child, &e);
    Require(fresh,
            "frame '" + e.child + "' has two parents ('" + it->second->parent + "' at " +
                it->second->where + " and '" + e.parent + "')",
            e.where);
    parents.insert(e.parent);
    frames.insert(e.parent);
    frames.insert(e.child);
  }
  Require(!edges.empty(), "no transform in this file", path);
  std::vector<std::string> roots;
  for (const std::string& f : frames) {
    if (up.count(f) == 0) roots.push_back(f);
  }
  // T_root_f through fixed transforms only; nullopt where the path has a movable joint.
  std::function<std::optional<Pose>(const std::string&, std::string*, int)> from_root =
      [&](const std::string& f, std::string* root, int depth) -> std::optional<Pose> {
    Require(depth < 10000, "the transforms form a loop through '" + f + "'", path);
    auto it = up.find(f);
    if (it == up.end()) {
      *root = f;
      return Pose{};
    }
    const std::optional<Pose> p = from_root(it->second->parent, root, depth + 1);
    if (!p || !it->second->fixed) return std::nullopt;
    return *p * it->second->T;
  };
  std::string base = options.base_frame;
  if (base.empty()) {
    std::string list;
    for (const std::string& r : roots) list += (list.empty() ? "'" : ", '") + r + "'";
    Require(roots.size() == 1,
            "the transforms have " + std::to_string(roots.size()) + " root frames (" + list +
                "): say which is the robot base (" + Param("base_frame") + ")",
            path);
    base = roots[0];
  }
  Require(frames.count(base) > 0,
          "no frame '" + base + "' in this file (" + Param("base_frame") + ")", path);
  std::string base_root;
  const std::optional<Pose> root_from_base = from_root(base, &base_root, 0);
  Require(root_from_base.has_value(),
          "frame '" + base + "' is not fixed to the root: it moves with a joint", path);
  ReadResult out;
  for (const Edge& e : edges) {
    if (parents.count(e.child) > 0) continue;  // not a leaf
    std::string root;
    const std::optional<Pose> root_from_leaf = from_root(e.child, &root, 0);
    if (!root_from_leaf) {
      out.warnings.push_back(path + ": frame '" + e.child +
                             "' moves with a joint: not a camera fixed to the base, left out");
      continue;
    }
    if (root != base_root || e.child == base) continue;  // another tree, or the base itself
    Pose base_from_frame = root_from_base->Inverse() * *root_from_leaf;
    if (!IsOpticalFrame(e.child, options.camera_frame)) {
      base_from_frame = base_from_frame * BodyFromOptical();
      if (options.camera_frame == CameraFrame::kAuto) {
        out.warnings.push_back(path + ": frame '" + e.child +
                               "' is taken as a ROS body frame (x forward, z up, REP 103) of the "
                               "camera; say camera_frame optical if it is the optical frame");
      }
    }
    geometry::Camera cam;
    cam.name = CameraNameOfFrame(e.child);
    Require(!cam.name.empty(), "frame '" + e.child + "' names no camera", e.where);
    SetWorldFromCamera(&cam, base_from_frame);
    out.rig.cameras.push_back(cam);
  }
  Require(!out.rig.cameras.empty(), "no camera frame fixed to '" + base + "' in this file", path);
  return out;
}

// The base-from-child transform written for a camera.
Pose CameraTransform(const geometry::Camera& cam, CameraFrame mode) {
  Pose p = WorldFromCamera(cam);
  if (mode == CameraFrame::kBody) p = p * BodyFromOptical().Inverse();
  return p;
}

// The child frame written, in words, for the files' header comments.
const char* FrameWords(const WriteOptions& options) {
  return options.camera_frame == CameraFrame::kBody ? "body frame (REP 103)" : "optical frame";
}

void RequirePosed(const geometry::Rig& rig, const std::string& format) {
  Require(!rig.cameras.empty(), "the rig has no camera", format);
  for (const geometry::Camera& c : rig.cameras) {
    Require(c.has_extrinsics,
            "camera '" + c.name + "' has no pose: " + format + " holds camera poses only", format);
  }
}

// The arguments of a static_transform_publisher (ROS 1 tf / tf2_ros, ROS 2 positional or
// flags) as the transform it publishes.
Edge EdgeOfArgs(const std::vector<std::string>& args, const std::string& where) {
  Edge e;
  e.where = where;
  const bool flags = !args.empty() && std::any_of(args.begin(), args.end(), [](const auto& a) {
    return a.rfind("--", 0) == 0 && a != "--ros-args";
  });
  double x = 0, y = 0, z = 0, qx = 0, qy = 0, qz = 0, qw = 1, roll = 0, pitch = 0, yaw = 0;
  bool quat = false, rpy = false;
  if (flags) {
    std::map<std::string, std::string> v;
    for (size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a == "--ros-args") break;
      Require(a.rfind("--", 0) == 0, "expected a flag (--x, --frame-id, ...), got '" + a + "'",
              where);
      Require(i + 1 < args.size(), "flag " + a + " has no value", where);
      v[a] = args[++i];
    }
    static const std::set<std::string> known = {
        "--x",  "--y",    "--z",     "--qx",  "--qy",       "--qz",
        "--qw", "--roll", "--pitch", "--yaw", "--frame-id", "--child-frame-id"};
    for (const auto& [k, s] : v) {
      Require(known.count(k) > 0, "unknown flag " + k, where);
    }
    auto num = [&](const char* k, double* out) {
      if (v.count(k)) *out = ParseNumber(v[k], Where(where, 0, k));
      return v.count(k) > 0;
    };
    num("--x", &x), num("--y", &y), num("--z", &z);
    quat = num("--qx", &qx) | num("--qy", &qy) | num("--qz", &qz) | num("--qw", &qw);
    rpy = num("--roll", &roll) | num("--pitch", &pitch) | num("--yaw", &yaw);
    Require(!(quat && rpy), "give the rotation as a quaternion or as roll/pitch/yaw, not both",
            where);
    Require(v.count("--frame-id") && v.count("--child-frame-id"),
            "needs --frame-id and --child-frame-id", where);
    e.parent = v["--frame-id"];
    e.child = v["--child-frame-id"];
  } else {
    size_t n = 0;
    std::vector<double> nums;
    while (n < args.size()) {
      char* end = nullptr;
      std::strtod(args[n].c_str(), &end);
      if (args[n].empty() || end != args[n].c_str() + args[n].size()) break;
      nums.push_back(ParseNumber(args[n], Where(where, 0, "argument " + std::to_string(n + 1))));
      ++n;
    }
    Require(nums.size() == 6 || nums.size() == 7,
            "expected x y z yaw pitch roll (6 numbers) or x y z qx qy qz qw (7 numbers) before "
            "the frames, got " +
                std::to_string(nums.size()) + " numbers",
            where);
    Require(args.size() >= n + 2, "expected frame_id and child_frame_id after the numbers", where);
    x = nums[0], y = nums[1], z = nums[2];
    if (nums.size() == 6) {
      yaw = nums[3], pitch = nums[4], roll = nums[5];
    } else {
      qx = nums[3], qy = nums[4], qz = nums[5], qw = nums[6];
      quat = true;
    }
    e.parent = args[n];
    e.child = args[n + 1];
    // ROS 1 tf: a publishing period in ms may follow.
    Require(args.size() <= n + 3, "unexpected arguments after the frames", where);
    if (args.size() == n + 3) ParseNumber(args[n + 2], Where(where, 0, "period_in_ms"));
  }
  e.T.t = {x, y, z};
  e.T.R = quat ? RotationFromQuaternion(qx, qy, qz, qw, where) : RotationFromRpy(roll, pitch, yaw);
  for (std::string* f : {&e.parent, &e.child}) {
    while (!f->empty() && f->front() == '/') f->erase(0, 1);  // tf2 frames have no leading '/'
    Require(!f->empty(), "empty frame name", where);
  }
  return e;
}

std::vector<std::string> Words(const std::string& s) {
  std::vector<std::string> w;
  std::istringstream in(s);
  for (std::string t; in >> t;) {
    if (t.size() >= 2 && (t.front() == '"' || t.front() == '\'') && t.back() == t.front()) {
      t = t.substr(1, t.size() - 2);
    }
    w.push_back(t);
  }
  return w;
}

void YamlQuaternionPose(YAML::Emitter& e, const Pose& p) {
  const Eigen::Vector4d q = QuaternionOf(p.R);
  e << YAML::Key << "translation" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "x" << YAML::Value << p.t.x() << YAML::Key << "y" << YAML::Value << p.t.y()
    << YAML::Key << "z" << YAML::Value << p.t.z() << YAML::EndMap;
  e << YAML::Key << "rotation" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "x" << YAML::Value << q[0] << YAML::Key << "y" << YAML::Value << q[1]
    << YAML::Key << "z" << YAML::Value << q[2] << YAML::Key << "w" << YAML::Value << q[3]
    << YAML::EndMap;
}

}  // namespace

// ---- easy_handeye2 (.calib) and easy_handeye (ROS 1) ----

ReadResult ReadEasyHandeye(const std::string& path, const std::string& text,
                           const ReadOptions& options) {
  const YAML::Node doc = LoadYaml(text, path);
  Require(doc.IsMap(), "expected an easy_handeye2 calibration (parameters, transform)", path);
  const YAML::Node params = doc["parameters"] ? doc["parameters"] : doc;  // ROS 1: flat
  const std::string pp = doc["parameters"] ? "parameters" : "";
  Require(params.IsMap(), "expected a mapping (calibration_type, tracking_base_frame, ...)",
          At(path, params), 0, pp);
  auto field = [&](const std::string& k) { return pp.empty() ? k : pp + "." + k; };
  bool eye_in_hand = false;
  if (params["calibration_type"]) {
    const std::string t = YamlString(params["calibration_type"], path, field("calibration_type"));
    Require(t == "eye_on_base" || t == "eye_in_hand",
            "expected eye_on_base or eye_in_hand, got '" + t + "'", At(path, params), 0,
            field("calibration_type"));
    eye_in_hand = t == "eye_in_hand";
  } else if (params["eye_on_hand"]) {
    eye_in_hand = params["eye_on_hand"].as<bool>(false);
  }
  Require(!eye_in_hand,
          "an eye-in-hand calibration (camera on the robot's hand): vergence's cameras stand "
          "fixed in the robot base; give an eye_on_base calibration",
          path, 0, field(params["calibration_type"] ? "calibration_type" : "eye_on_hand"));
  Edge e;
  e.where = path;
  e.parent = params["robot_base_frame"]
                 ? YamlString(params["robot_base_frame"], path, field("robot_base_frame"))
                 : "base_link";
  e.child =
      YamlString(Key(params, "tracking_base_frame", path, pp), path, field("tracking_base_frame"));
  if (doc["transform"]) {  // easy_handeye2: translation {x,y,z}, rotation {x,y,z,w}
    const YAML::Node t = doc["transform"];
    const YAML::Node tr = Key(t, "translation", path, "transform");
    const YAML::Node rot = Key(t, "rotation", path, "transform");
    auto n = [&](const YAML::Node& m, const char* k, const std::string& base) {
      return YamlNumber(Key(m, k, path, base), path, base + "." + k);
    };
    e.T.t = {n(tr, "x", "transform.translation"), n(tr, "y", "transform.translation"),
             n(tr, "z", "transform.translation")};
    e.T.R =
        RotationFromQuaternion(n(rot, "x", "transform.rotation"), n(rot, "y", "transform.rotation"),
                               n(rot, "z", "transform.rotation"), n(rot, "w", "transform.rotation"),
                               Where(At(path, rot), 0, "transform.rotation"));
  } else {  // easy_handeye (ROS 1): transformation {x, y, z, qx, qy, qz, qw}
    const YAML::Node t = Key(doc, "transformation", path, "");
    auto n = [&](const char* k) {
      return YamlNumber(Key(t, k, path, "transformation"), path,
                        std::string("transformation.") + k);
    };
    e.T.t = {n("x"), n("y"), n("z")};
    e.T.R = RotationFromQuaternion(n("qx"), n("qy"), n("qz"), n("qw"),
                                   Where(At(path, t), 0, "transformation"));
  }
  return CamerasOfTree({e}, options, path);
}

std::string WriteEasyHandeye(const geometry::Camera& cam, const WriteOptions& options) {
  Require(cam.has_extrinsics,
          "camera '" + cam.name + "' has no pose: an easy_handeye2 calibration is a pose",
          "easy_handeye2");
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap << YAML::Key << "parameters" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << "vergence_" + cam.name;
  e << YAML::Key << "calibration_type" << YAML::Value << "eye_on_base";
  e << YAML::Key << "robot_base_frame" << YAML::Value << options.base_frame;
  e << YAML::Key << "robot_effector_frame" << YAML::Value << "tool0";
  e << YAML::Key << "tracking_base_frame" << YAML::Value
    << FrameOfCamera(cam.name, options.camera_frame);
  e << YAML::Key << "tracking_marker_frame" << YAML::Value << "tracking_marker";
  e << YAML::Key << "freehand_robot_movement" << YAML::Value << true;
  e << YAML::Key << "move_group_namespace" << YAML::Value << "/";
  e << YAML::Key << "move_group" << YAML::Value << "manipulator";
  e << YAML::EndMap;
  e << YAML::Key << "transform" << YAML::Value << YAML::BeginMap;
  YamlQuaternionPose(e, CameraTransform(cam, options.camera_frame));
  e << YAML::EndMap << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

// ---- static_transform_publisher command lines (tf) ----

ReadResult ReadTf(const std::string& path, const std::string& text, const ReadOptions& options) {
  std::vector<Edge> edges;
  const std::string key = "static_transform_publisher";
  // Line numbers of each offset, for messages.
  auto line_of = [&](size_t off) {
    return 1 + static_cast<int>(std::count(text.begin(), text.begin() + off, '\n'));
  };
  // The command's name as a word of its own (after a blank, a quote or a path's '/'), not
  // inside a frame name such as "x_static_transform_publisher_link".
  auto is_command = [&](size_t at) {
    const size_t end = at + key.size();
    return (at == 0 || std::strchr(" \t\n/'\"", text[at - 1]) != nullptr) &&
           (end == text.size() || std::strchr(" \t\r\n'\"\\", text[end]) != nullptr);
  };
  for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    if (!is_command(at)) continue;
    const size_t bol = text.rfind('\n', at) == std::string::npos ? 0 : text.rfind('\n', at) + 1;
    const std::string before = text.substr(bol, at - bol);
    if (before.find('#') != std::string::npos) continue;  // a comment
    const std::string where = path + ":" + std::to_string(line_of(at));
    std::vector<std::string> args;
    const bool in_python = at > 0 && (text[at - 1] == '"' || text[at - 1] == '\'');
    if (in_python) {
      // A ROS 2 Python launch file: executable="static_transform_publisher", ...,
      // arguments=["--x", "0.1", ...] (comments in the list skipped).
      const size_t list = text.find("arguments", at);
      const size_t open = list == std::string::npos ? list : text.find('[', list);
      const size_t close = open == std::string::npos ? open : text.find(']', open);
      Require(close != std::string::npos, "no arguments=[...] list after the node", where);
      std::istringstream in(text.substr(open + 1, close - open - 1));
      for (std::string line; std::getline(in, line);) {
        const size_t hash = line.find('#');
        if (hash != std::string::npos) line.resize(hash);
        for (size_t q = 0; (q = line.find_first_of("\"'", q)) != std::string::npos;) {
          const size_t end = line.find(line[q], q + 1);
          Require(end != std::string::npos, "unterminated string in the arguments list", where);
          args.push_back(line.substr(q + 1, end - q - 1));
          q = end + 1;
        }
      }
    } else {
      const size_t eol = text.find('\n', at);
      std::string rest = text.substr(
          at + key.size(), eol == std::string::npos ? std::string::npos : eol - at - key.size());
      // A shell line continued with '\'.
      size_t from = eol;
      while (!rest.empty() && rest.find_last_not_of(" \t\r") != std::string::npos &&
             rest[rest.find_last_not_of(" \t\r")] == '\\' && from != std::string::npos) {
        rest.resize(rest.find_last_not_of(" \t\r"));
        const size_t e2 = text.find('\n', from + 1);
        rest += " " +
                text.substr(from + 1, e2 == std::string::npos ? std::string::npos : e2 - from - 1);
        from = e2;
      }
      args = Words(rest);
      // A launch-file args="..." attribute or a trailing shell word such as '&'.
      while (!args.empty() && (args.back() == "&" || args.back() == ";")) args.pop_back();
    }
    edges.push_back(EdgeOfArgs(args, where));
  }
  Require(!edges.empty(),
          "no static_transform_publisher command in this file (expected lines such as 'ros2 run "
          "tf2_ros static_transform_publisher --x 0.1 ... --frame-id base_link "
          "--child-frame-id left_optical_frame')",
          path);
  return CamerasOfTree(edges, options, path);
}

std::string WriteTf(const geometry::Rig& rig, const WriteOptions& options) {
  RequirePosed(rig, "tf");
  std::ostringstream out;
  out << "# vergence rig: one ROS 2 static transform per camera (parent " << options.base_frame
      << ", child the camera's " << FrameWords(options) << "); quaternion x y z w\n";
  for (const geometry::Camera& cam : rig.cameras) {
    const Pose p = CameraTransform(cam, options.camera_frame);
    const Eigen::Vector4d q = QuaternionOf(p.R);
    out << "ros2 run tf2_ros static_transform_publisher --x " << Num(p.t.x()) << " --y "
        << Num(p.t.y()) << " --z " << Num(p.t.z()) << " --qx " << Num(q[0]) << " --qy " << Num(q[1])
        << " --qz " << Num(q[2]) << " --qw " << Num(q[3]) << " --frame-id " << options.base_frame
        << " --child-frame-id " << FrameOfCamera(cam.name, options.camera_frame) << "\n";
  }
  return out.str();
}

// ---- MoveIt Calibration launch files (XML) ----

namespace {

// Text for an XML comment, which may not hold "--" (the printer writes comments verbatim):
// a user's frame name such as "a--b" would otherwise end the file's comment early.
std::string CommentText(std::string text) {
  for (size_t at = text.find("--"); at != std::string::npos; at = text.find("--", at)) {
    text.replace(at, 2, "- -");
  }
  return text;
}

void LoadXml(tinyxml2::XMLDocument* doc, const std::string& path, const std::string& text) {
  if (doc->Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    throw InputError(Where(path, doc->ErrorLineNum()) + "not valid XML: " + doc->ErrorStr());
  }
}

void Collect(const tinyxml2::XMLElement* e, const std::string& name,
             std::vector<const tinyxml2::XMLElement*>* out) {
  for (; e != nullptr; e = e->NextSiblingElement()) {
    if (name == e->Name()) out->push_back(e);
    Collect(e->FirstChildElement(), name, out);
  }
}

}  // namespace

ReadResult ReadMoveit(const std::string& path, const std::string& text,
                      const ReadOptions& options) {
  tinyxml2::XMLDocument doc;
  LoadXml(&doc, path, text);
  std::vector<const tinyxml2::XMLElement*> nodes;
  Collect(doc.FirstChildElement(), "node", &nodes);
  std::vector<Edge> edges;
  for (const tinyxml2::XMLElement* n : nodes) {
    const char* type = n->Attribute("type");
    if (type == nullptr || std::string(type) != "static_transform_publisher") continue;
    const std::string where = path + ":" + std::to_string(n->GetLineNum());
    const char* args = n->Attribute("args");
    Require(args != nullptr, "a static_transform_publisher node without args", where);
    edges.push_back(EdgeOfArgs(Words(args), where));
  }
  Require(!edges.empty(), "no static_transform_publisher node in this launch file", path);
  return CamerasOfTree(edges, options, path, FrameNames::kXml);
}

std::string WriteMoveit(const geometry::Rig& rig, const WriteOptions& options) {
  RequirePosed(rig, "moveit");
  tinyxml2::XMLPrinter out;
  out.OpenElement("launch");
  out.PushComment(CommentText(" vergence rig: the camera poses in " + options.base_frame +
                              " as MoveIt Calibration writes them (args: x y z qx qy qz qw "
                              "frame_id child_frame_id) ")
                      .c_str());
  for (const geometry::Camera& cam : rig.cameras) {
    const Pose p = CameraTransform(cam, options.camera_frame);
    const Eigen::Vector4d q = QuaternionOf(p.R);
    const Eigen::Vector3d rpy = RpyOf(p.R);
    out.PushComment((" xyz=\"" + Num(p.t.x()) + " " + Num(p.t.y()) + " " + Num(p.t.z()) +
                     "\" rpy=\"" + Num(rpy[0]) + " " + Num(rpy[1]) + " " + Num(rpy[2]) + "\" ")
                        .c_str());
    out.OpenElement("node");
    out.PushAttribute("pkg", "tf2_ros");
    out.PushAttribute("type", "static_transform_publisher");
    out.PushAttribute("name", (cam.name + "_broadcaster").c_str());
    out.PushAttribute(
        "args", (Num(p.t.x()) + " " + Num(p.t.y()) + " " + Num(p.t.z()) + " " + Num(q[0]) + " " +
                 Num(q[1]) + " " + Num(q[2]) + " " + Num(q[3]) + " " + options.base_frame + " " +
                 FrameOfCamera(cam.name, options.camera_frame))
                    .c_str());
    out.CloseElement();
  }
  out.CloseElement();
  return out.CStr();
}

// ---- URDF joints ----

ReadResult ReadUrdf(const std::string& path, const std::string& text, const ReadOptions& options) {
  tinyxml2::XMLDocument doc;
  LoadXml(&doc, path, text);
  std::vector<const tinyxml2::XMLElement*> joints;
  Collect(doc.FirstChildElement(), "joint", &joints);
  std::vector<Edge> edges;
  for (const tinyxml2::XMLElement* j : joints) {
    const std::string where = path + ":" + std::to_string(j->GetLineNum());
    const tinyxml2::XMLElement* parent = j->FirstChildElement("parent");
    const tinyxml2::XMLElement* child = j->FirstChildElement("child");
    if (parent == nullptr && child == nullptr) continue;  // a transmission's <joint name=...>
    Require(parent && child && parent->Attribute("link") && child->Attribute("link"),
            "a joint needs <parent link=...> and <child link=...>", where);
    Edge e;
    e.where = where;
    e.parent = parent->Attribute("link");
    e.child = child->Attribute("link");
    const char* type = j->Attribute("type");
    e.fixed = type != nullptr && std::string(type) == "fixed";
    if (const tinyxml2::XMLElement* o = j->FirstChildElement("origin")) {
      auto triple = [&](const char* attr) {
        Eigen::Vector3d v = Eigen::Vector3d::Zero();
        if (const char* s = o->Attribute(attr)) {
          const std::vector<std::string> w = Words(s);
          Require(w.size() == 3, std::string("expected 3 numbers in ") + attr, where, 0,
                  std::string("origin.") + attr);
          for (int k = 0; k < 3; ++k)
            v[k] = ParseNumber(w[k], Where(where, 0, std::string("origin.") + attr));
        }
        return v;
      };
      e.T.t = triple("xyz");
      const Eigen::Vector3d rpy = triple("rpy");
      e.T.R = RotationFromRpy(rpy[0], rpy[1], rpy[2]);
    }
    edges.push_back(e);
  }
  Require(!edges.empty(), "no <joint> with a parent and a child link in this file", path);
  return CamerasOfTree(edges, options, path, FrameNames::kXml);
}

std::string WriteUrdf(const geometry::Rig& rig, const WriteOptions& options) {
  RequirePosed(rig, "urdf");
  tinyxml2::XMLPrinter out;
  out.PushDeclaration("xml version=\"1.0\"");
  out.PushComment(CommentText(" vergence rig: one fixed joint per camera, parent " +
                              options.base_frame + ", child the camera's " + FrameWords(options) +
                              "; rpy: R = Rz(yaw) Ry(pitch) Rx(roll) ")
                      .c_str());
  out.OpenElement("robot");
  out.PushAttribute("name", "vergence_rig");
  out.OpenElement("link");
  out.PushAttribute("name", options.base_frame.c_str());
  out.CloseElement();
  for (const geometry::Camera& cam : rig.cameras) {
    const Pose p = CameraTransform(cam, options.camera_frame);
    const Eigen::Vector3d rpy = RpyOf(p.R);
    const std::string frame = FrameOfCamera(cam.name, options.camera_frame);
    out.OpenElement("link");
    out.PushAttribute("name", frame.c_str());
    out.CloseElement();
    out.OpenElement("joint");
    out.PushAttribute("name", (frame + "_joint").c_str());
    out.PushAttribute("type", "fixed");
    out.OpenElement("parent");
    out.PushAttribute("link", options.base_frame.c_str());
    out.CloseElement();
    out.OpenElement("child");
    out.PushAttribute("link", frame.c_str());
    out.CloseElement();
    out.OpenElement("origin");
    out.PushAttribute("xyz", (Num(p.t.x()) + " " + Num(p.t.y()) + " " + Num(p.t.z())).c_str());
    out.PushAttribute("rpy", (Num(rpy[0]) + " " + Num(rpy[1]) + " " + Num(rpy[2])).c_str());
    out.CloseElement();
    out.CloseElement();
  }
  out.CloseElement();
  return out.CStr();
}

}  // namespace vergence::interop::internal
