#include "vergence/recording/tf_tree.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <set>

#include "vergence/util/error.h"

namespace vergence::recording {

RigidPose RigidPose::operator*(const RigidPose& b) const {
  RigidPose out;
  out.rotation = (rotation * b.rotation).normalized();
  out.translation = rotation * b.translation + translation;
  return out;
}

RigidPose RigidPose::Inverse() const {
  RigidPose out;
  out.rotation = rotation.conjugate();
  out.translation = -(out.rotation * translation);
  return out;
}

RigidPose Interpolate(const RigidPose& a, const RigidPose& b, double s) {
  RigidPose out;
  out.translation = (1.0 - s) * a.translation + s * b.translation;
  out.rotation = a.rotation.slerp(s, b.rotation).normalized();  // Eigen takes the shorter arc
  return out;
}

void TfTree::Add(const std::string& parent, const std::string& child, std::int64_t stamp_ns,
                 const RigidPose& pose, bool is_static, const std::string& where) {
  Require(!parent.empty() && !child.empty(),
          "a transform needs a parent frame (header.frame_id) and a child frame "
          "(child_frame_id), got '" +
              parent + "' -> '" + child + "'",
          where);
  Require(parent != child, "a transform from frame '" + parent + "' to itself", where);
  RigidPose p = pose;
  const double norm = p.rotation.norm();
  Require(std::isfinite(norm) && std::abs(norm - 1.0) < 1e-3 && p.translation.allFinite(),
          "transform '" + parent + "' -> '" + child +
              "': expected a finite translation and a unit quaternion, got a norm of " +
              std::to_string(norm),
          where);
  p.rotation.normalize();
  const auto key = std::make_pair(parent, child);
  auto it = index_.find(key);
  int e = 0;
  if (it == index_.end()) {
    e = static_cast<int>(edges_.size());
    edges_.push_back({parent, child, false, {}, {}, {}});
    index_[key] = e;
    frame_edges_[parent].push_back(e);
    frame_edges_[child].push_back(e);
  } else {
    e = it->second;
  }
  Edge& edge = edges_[e];
  if (is_static) {
    edge.is_static = true;
    edge.static_pose = p;
    return;
  }
  if (!edge.stamps.empty()) {
    const std::int64_t last = edge.stamps.back();
    if (stamp_ns < last) {
      throw InputError((where.empty() ? std::string() : where + ": ") +
                       "stamps go backwards on transform '" + parent + "' -> '" + child +
                       "': " + std::to_string(stamp_ns) + " ns after " + std::to_string(last) +
                       " ns (expected non-decreasing header stamps)");
    }
    if (stamp_ns == last) {
      edge.poses.back() = p;
      return;
    }
  }
  edge.stamps.push_back(stamp_ns);
  edge.poses.push_back(p);
}

bool TfTree::HasFrame(const std::string& frame) const { return frame_edges_.count(frame) > 0; }

std::vector<std::string> TfTree::Frames() const {
  std::vector<std::string> out;
  for (const auto& [f, e] : frame_edges_) out.push_back(f);
  return out;
}

std::vector<std::string> TfTree::Connected(const std::string& frame) const {
  std::set<std::string> seen = {frame};
  std::deque<std::string> queue = {frame};
  while (!queue.empty()) {
    const std::string f = queue.front();
    queue.pop_front();
    auto it = frame_edges_.find(f);
    if (it == frame_edges_.end()) continue;
    for (int e : it->second) {
      for (const std::string& next : {edges_[e].parent, edges_[e].child}) {
        if (seen.insert(next).second) queue.push_back(next);
      }
    }
  }
  return {seen.begin(), seen.end()};
}

namespace {

std::string List(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) out += (i ? ", '" : "'") + names[i] + "'";
  return out.empty() ? "none" : out;
}

}  // namespace

std::vector<TfTree::Step> TfTree::Path(const std::string& base, const std::string& tool) const {
  Require(HasFrame(base),
          "base frame '" + base + "' is not in the transform tree; its frames: " + List(Frames()));
  Require(HasFrame(tool),
          "tool frame '" + tool + "' is not in the transform tree; its frames: " + List(Frames()));
  if (base == tool) return {};
  // Breadth first from the base: the path with the fewest edges.
  std::map<std::string, std::pair<std::string, Step>> came_from;
  std::deque<std::string> queue = {base};
  came_from[base] = {"", {}};
  while (!queue.empty() && came_from.count(tool) == 0) {
    const std::string f = queue.front();
    queue.pop_front();
    for (int e : frame_edges_.at(f)) {
      const Edge& edge = edges_[e];
      const bool forward = edge.parent == f;  // base side is the parent: walk it as it is
      const std::string& next = forward ? edge.child : edge.parent;
      if (came_from.count(next) > 0) continue;
      came_from[next] = {f, {e, !forward}};
      queue.push_back(next);
    }
  }
  if (came_from.count(tool) == 0) {
    throw InputError("tool frame '" + tool + "' is not reachable from base frame '" + base +
                     "' in the transform tree; the frames connected to '" + base +
                     "': " + List(Connected(base)));
  }
  std::vector<Step> path;
  for (std::string f = tool; f != base; f = came_from.at(f).first) {
    path.push_back(came_from.at(f).second);
  }
  std::reverse(path.begin(), path.end());
  return path;
}

TfTree::Lookup TfTree::At(const std::vector<Step>& path, std::int64_t t_ns,
                          double max_gap_s) const {
  Lookup out;
  RigidPose total;
  for (const Step& step : path) {
    const Edge& edge = edges_[step.edge];
    RigidPose p;
    if (edge.stamps.empty()) {
      p = edge.static_pose;
    } else {
      const auto& s = edge.stamps;
      auto hi = std::lower_bound(s.begin(), s.end(), t_ns);
      if (hi != s.end() && *hi == t_ns) {
        p = edge.poses[hi - s.begin()];
      } else if (hi == s.begin() || hi == s.end()) {
        out.outside = true;
        out.gap_s = std::numeric_limits<double>::infinity();
        return out;
      } else {
        const size_t j = hi - s.begin();
        const std::int64_t a = s[j - 1], b = s[j];
        const double gap = 1e-9 * static_cast<double>(std::max(t_ns - a, b - t_ns));
        out.gap_s = std::max(out.gap_s, gap);
        const double frac = static_cast<double>(t_ns - a) / static_cast<double>(b - a);
        p = Interpolate(edge.poses[j - 1], edge.poses[j], frac);
      }
    }
    total = total * (step.inverse ? p.Inverse() : p);
  }
  if (out.gap_s <= max_gap_s) out.pose = total;
  return out;
}

std::vector<std::int64_t> TfTree::Stamps(const std::vector<Step>& path) const {
  std::vector<std::int64_t> out;
  for (const Step& step : path) {
    const auto& s = edges_[step.edge].stamps;
    out.insert(out.end(), s.begin(), s.end());
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

double TfTree::LargestGap(const std::vector<Step>& path) const {
  std::int64_t gap = 0;
  for (const Step& step : path) {
    const auto& s = edges_[step.edge].stamps;
    for (size_t i = 1; i < s.size(); ++i) gap = std::max(gap, s[i] - s[i - 1]);
  }
  return 1e-9 * static_cast<double>(gap);
}

bool TfTree::HasDynamicEdge(const std::vector<Step>& path) const {
  for (const Step& step : path) {
    if (!edges_[step.edge].stamps.empty()) return true;
  }
  return false;
}

}  // namespace vergence::recording
