// The transform tree against closed forms: composition through intermediate frames with edges
// walked both ways, static edges, interpolation between stamps (linear translation, slerp),
// the gap and outside rules.
#include "vergence/recording/tf_tree.h"

#include <gtest/gtest.h>

#include <cmath>

#include "testing/input_error.h"

namespace vergence::recording {
namespace {

RigidPose Pose(double x, double y, double z, double angle, Eigen::Vector3d axis) {
  RigidPose p;
  p.translation = Eigen::Vector3d(x, y, z);
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
  return p;
}

// A point through the pose, as 4x4 matrices would do it.
Eigen::Vector3d Apply(const RigidPose& p, const Eigen::Vector3d& v) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = p.rotation.toRotationMatrix();
  m.block<3, 1>(0, 3) = p.translation;
  return (m * v.homogeneous()).head<3>();
}

void ExpectNear(const RigidPose& a, const RigidPose& b, double tol) {
  EXPECT_LT((a.translation - b.translation).norm(), tol);
  EXPECT_LT(a.rotation.angularDistance(b.rotation), tol);
}

constexpr std::int64_t kSec = 1000000000LL;

TEST(TfTree, ComposesThroughIntermediateFramesWalkingEdgesBothWays) {
  // base -> mount (static), tool -> flange (stored child-to-parent the "wrong" way:
  // parent tool, child flange), mount -> flange (dynamic). Path base -> tool:
  // base->mount, mount->flange, (tool->flange)^-1.
  TfTree tree;
  const RigidPose base_mount = Pose(0.1, 0.2, 0.3, 0.4, {1, 2, 3});
  const RigidPose mount_flange = Pose(-0.5, 0.05, 0.7, 1.1, {0, 1, 1});
  const RigidPose tool_flange = Pose(0.0, 0.0, -0.12, 0.3, {1, 0, 0});
  tree.Add("base", "mount", 0, base_mount, true);
  tree.Add("mount", "flange", 5 * kSec, mount_flange, false);
  tree.Add("tool", "flange", 5 * kSec, tool_flange, false);
  tree.Add("base", "camera_rack", 0, Pose(1, 1, 1, 0, {0, 0, 1}), true);
  const auto path = tree.Path("base", "tool");
  ASSERT_EQ(path.size(), 3u);
  EXPECT_FALSE(path[0].inverse);
  EXPECT_FALSE(path[1].inverse);
  EXPECT_TRUE(path[2].inverse);
  const TfTree::Lookup l = tree.At(path, 5 * kSec, 0.05);
  ASSERT_TRUE(l.pose);
  // Closed form with 4x4 matrices: p_base = M_bm M_mf M_tf^-1 p_tool.
  Eigen::Matrix4d bm = Eigen::Matrix4d::Identity(), mf = bm, tf = bm;
  bm.block<3, 3>(0, 0) = base_mount.rotation.toRotationMatrix();
  bm.block<3, 1>(0, 3) = base_mount.translation;
  mf.block<3, 3>(0, 0) = mount_flange.rotation.toRotationMatrix();
  mf.block<3, 1>(0, 3) = mount_flange.translation;
  tf.block<3, 3>(0, 0) = tool_flange.rotation.toRotationMatrix();
  tf.block<3, 1>(0, 3) = tool_flange.translation;
  const Eigen::Matrix4d expected = bm * mf * tf.inverse();
  for (const Eigen::Vector3d v : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.3, -0.2, 0.9)}) {
    EXPECT_LT((Apply(*l.pose, v) - (expected * v.homogeneous()).head<3>()).norm(), 1e-12);
  }
  // The reverse path is the inverse.
  const TfTree::Lookup r = tree.At(tree.Path("tool", "base"), 5 * kSec, 0.05);
  ASSERT_TRUE(r.pose);
  ExpectNear(*r.pose, l.pose->Inverse(), 1e-12);
}

TEST(TfTree, StaticEdgesHoldAtEveryTime) {
  TfTree tree;
  const RigidPose p = Pose(0.1, 0.2, 0.3, 0.4, {1, 0, 0});
  tree.Add("base", "tool", 100 * kSec, p, true);
  const auto path = tree.Path("base", "tool");
  EXPECT_FALSE(tree.HasDynamicEdge(path));
  for (std::int64_t t : {std::int64_t{0}, 100 * kSec, 1000000 * kSec}) {
    const TfTree::Lookup l = tree.At(path, t, 0.0);
    ASSERT_TRUE(l.pose) << t;
    ExpectNear(*l.pose, p, 1e-15);
  }
  EXPECT_TRUE(tree.Stamps(path).empty());
}

TEST(TfTree, InterpolatesLinearlyInTranslationAndBySlerpInRotation) {
  TfTree tree;
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
  const double a0 = 0.2, a1 = 0.9;  // radians about one axis: slerp is the linear angle
  const Eigen::Vector3d t0(0.1, 0.2, 0.3), t1(0.5, -0.1, 0.35);
  RigidPose p0, p1;
  p0.translation = t0;
  p0.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(a0, axis));
  p1.translation = t1;
  p1.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(a1, axis));
  const std::int64_t s0 = 1700000000 * kSec + 123, s1 = s0 + 40000000;  // 40 ms apart
  tree.Add("base", "tool", s0, p0, false);
  tree.Add("base", "tool", s1, p1, false);
  const auto path = tree.Path("base", "tool");
  for (std::int64_t dt : {std::int64_t{0}, std::int64_t{1}, std::int64_t{10000000},
                          std::int64_t{25000000}, std::int64_t{39999999}, std::int64_t{40000000}}) {
    const TfTree::Lookup l = tree.At(path, s0 + dt, 0.05);
    ASSERT_TRUE(l.pose) << dt;
    const double s = static_cast<double>(dt) / 40000000.0;
    const Eigen::Vector3d t = t0 + s * (t1 - t0);
    const Eigen::Quaterniond q(Eigen::AngleAxisd(a0 + s * (a1 - a0), axis));
    EXPECT_LT((l.pose->translation - t).norm(), 1e-9) << dt;
    EXPECT_LT(l.pose->rotation.angularDistance(q), 1e-9) << dt;
  }
  // The short way round: q and -q are one rotation; slerp must not take the long arc.
  TfTree flip;
  RigidPose n1 = p1;
  n1.rotation.coeffs() = -n1.rotation.coeffs();
  flip.Add("base", "tool", s0, p0, false);
  flip.Add("base", "tool", s1, n1, false);
  const TfTree::Lookup mid = flip.At(flip.Path("base", "tool"), s0 + 20000000, 0.05);
  ASSERT_TRUE(mid.pose);
  EXPECT_LT(mid.pose->rotation.angularDistance(
                Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * (a0 + a1), axis))),
            1e-9);
}

TEST(TfTree, DropsTimesOutsideOrBeyondTheGap) {
  TfTree tree;
  const RigidPose p = Pose(0, 0, 0, 0, {0, 0, 1});
  tree.Add("base", "tool", 10 * kSec, p, false);
  tree.Add("base", "tool", 10 * kSec + 100000000, p, false);  // 0.1 s
  tree.Add("base", "tool", 10 * kSec + 120000000, p, false);  // 0.02 s later
  const auto path = tree.Path("base", "tool");
  EXPECT_NEAR(tree.LargestGap(path), 0.1, 1e-12);
  // Before the first and after the last sample: outside.
  TfTree::Lookup l = tree.At(path, 10 * kSec - 1, 1.0);
  EXPECT_FALSE(l.pose);
  EXPECT_TRUE(l.outside);
  l = tree.At(path, 10 * kSec + 120000001, 1.0);
  EXPECT_FALSE(l.pose);
  EXPECT_TRUE(l.outside);
  // In the 0.1 s hole: 0.06 s from the far side is beyond a 0.05 s gap, 0.05 is not.
  l = tree.At(path, 10 * kSec + 40000000, 0.05);
  EXPECT_FALSE(l.pose);
  EXPECT_FALSE(l.outside);
  EXPECT_NEAR(l.gap_s, 0.06, 1e-12);
  l = tree.At(path, 10 * kSec + 50000000, 0.05);
  EXPECT_TRUE(l.pose);
  EXPECT_NEAR(l.gap_s, 0.05, 1e-12);
  // At a sample: no other needed.
  EXPECT_TRUE(tree.At(path, 10 * kSec, 0.0).pose);
  EXPECT_TRUE(tree.At(path, 10 * kSec + 110000000, 0.01).pose);
}

TEST(TfTree, RefusesUnreachableFramesBackwardsStampsAndBadRotations) {
  TfTree tree;
  const RigidPose p = Pose(0, 0, 0, 0, {0, 0, 1});
  tree.Add("base", "link1", 0, p, true);
  tree.Add("link1", "link2", 0, p, true);
  tree.Add("world", "tool", 5, p, false);
  vergence::testing::ExpectInputError([&] { tree.Path("base", "tool"); },
                                      "the frames connected to 'base': 'base', 'link1', 'link2'");
  vergence::testing::ExpectInputError([&] { tree.Path("base", "flange"); },
                                      "tool frame 'flange' is not in the transform tree");
  vergence::testing::ExpectInputError(
      [&] { tree.Add("world", "tool", 4, p, false, "rec.mcap: topic '/tf'"); },
      "rec.mcap: topic '/tf': stamps go backwards");
  RigidPose bad = p;
  bad.rotation.coeffs() *= 2.0;
  vergence::testing::ExpectInputError([&] { tree.Add("world", "tool", 6, bad, false); },
                                      "unit quaternion");
}

}  // namespace
}  // namespace vergence::recording
