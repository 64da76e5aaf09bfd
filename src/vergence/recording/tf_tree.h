// The transform tree of a recording (/tf, /tf_static, or an image folder's poses as one edge):
// the pose of one frame in another at any time, composed along the tree through every
// intermediate frame and interpolated between each edge's two nearest samples (linear in
// translation, slerp in rotation). Edges may be walked either way (a child-to-parent step
// uses the inverse). A static edge (from /tf_static) holds at every time.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace vergence::recording {

// A rigid transform: p_parent = rotation * p_child + translation.
struct RigidPose {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  RigidPose operator*(const RigidPose& b) const;  // this ∘ b
  RigidPose Inverse() const;
};

// Linear in translation, slerp in rotation (the shorter arc), s in [0, 1].
RigidPose Interpolate(const RigidPose& a, const RigidPose& b, double s);

class TfTree {
 public:
  // One sample of the edge parent -> child at `stamp_ns`. Samples of a dynamic edge must come
  // in non-decreasing stamp order: an earlier stamp than the edge's last throws InputError
  // naming `where` (the topic and byte offset the caller read it from); an equal stamp
  // replaces the sample. A static sample replaces the edge's static value.
  void Add(const std::string& parent, const std::string& child, std::int64_t stamp_ns,
           const RigidPose& pose, bool is_static, const std::string& where = "");

  bool HasFrame(const std::string& frame) const;
  std::vector<std::string> Frames() const;                             // sorted
  std::vector<std::string> Connected(const std::string& frame) const;  // sorted, frame included

  // One step of a path: an edge walked from parent to child, or against it (inverse).
  struct Step {
    int edge = -1;
    bool inverse = false;
  };
  // The path from `base` to `tool` (the fewest edges). Throws InputError when either frame is
  // not in the tree, or `tool` is not reachable from `base` (naming the frames that are).
  std::vector<Step> Path(const std::string& base, const std::string& tool) const;

  struct Lookup {
    std::optional<RigidPose> pose;  // the tool in the base; nullopt: outside or beyond the gap
    // The largest distance (s) from the time to a dynamic edge's sample on either side used
    // (0 at a sample); +inf when the time is outside an edge's samples.
    double gap_s = 0;
    bool outside = false;
  };
  // The composed pose at `t_ns`; nullopt (with the reason) when a dynamic edge of the path has
  // no sample on both sides within `max_gap_s` (a time equal to a sample needs no other).
  Lookup At(const std::vector<Step>& path, std::int64_t t_ns, double max_gap_s) const;

  // The union of the stamps of the path's dynamic edges (sorted, unique): the robot's own rate.
  std::vector<std::int64_t> Stamps(const std::vector<Step>& path) const;
  // The largest interval (s) between consecutive samples of the path's dynamic edges (0 when
  // they have one sample or none).
  double LargestGap(const std::vector<Step>& path) const;
  bool HasDynamicEdge(const std::vector<Step>& path) const;

  struct Edge {
    std::string parent, child;
    bool is_static = false;
    RigidPose static_pose;
    std::vector<std::int64_t> stamps;
    std::vector<RigidPose> poses;
  };
  const std::vector<Edge>& Edges() const { return edges_; }

 private:
  std::vector<Edge> edges_;
  std::map<std::pair<std::string, std::string>, int> index_;  // (parent, child) -> edge
  std::map<std::string, std::vector<int>> frame_edges_;
};

}  // namespace vergence::recording
