#include "vergence/calibration/board_simulate.h"

#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "vergence/board/draw.h"
#include "vergence/imaging/render.h"
#include "vergence/util/error.h"
#include "vergence/util/hash.h"

namespace vergence::calibration {
namespace {

bool Radiance01(double v) { return std::isfinite(v) && v >= 0 && v <= 1; }

}  // namespace

void BoardSimulateOptions::Check() const {
  Require(std::isfinite(board_spin) && board_spin >= 0 && board_spin <= 180,
          Param("board_spin") + ": expected 0 to 180 degrees");
  imaging.Check();
  Require(supersample >= 1 && supersample <= 32, Param("supersample") + ": expected 1 to 32");
  Require(Radiance01(black) && Radiance01(white) && Radiance01(background) &&
              Radiance01(occluder_reflectance),
          "radiances must be within 0..1");
  Require(board_in_tool.matrix().allFinite(), Param("board_in_tool") + ": must be finite");
  if (occluder) {
    for (int k = 0; k < 3; ++k) {
      Require(occluder->min[k] < occluder->max[k],
              Param("occluder") + ": every range A:B needs A < B (a box of some size)");
    }
  }
}

uint64_t BoardViewSeed(uint64_t seed, int sample, int camera) {
  return SplitMix64(SplitMix64(seed) ^ (static_cast<uint64_t>(sample) << 8 | camera));
}

BoardPoses SimulateBoardPoses(const geometry::Rig& truth, const board::Board& board,
                              const BoardSimulateOptions& options) {
  options.Check();
  SimulateOptions o = options.poses;
  const Eigen::Matrix3d R_tb = options.board_in_tool.linear();
  const Eigen::Vector3d centre_in_board(board.width / 2, board.height / 2, 0);
  o.orientations = true;
  o.tool_offset = options.board_in_tool * centre_in_board;
  o.noise_px = 0;
  o.outlier_fraction = 0;
  o.drop_fraction = 0;
  const Eigen::Vector3d target = 0.5 * (o.box_min + o.box_max);
  // Facing the cameras from the box's centre: the designed board pose's untilted orientation
  // there (DesignBoardPoses, rule 3).
  BoardPoseOptions facing;
  facing.poses = 1;
  facing.max_tilt_deg = 0;
  facing.reach = Box{target, target};
  const Eigen::Matrix3d R_wb =
      DesignBoardPoses(truth, board, options.board_in_tool, facing).world_from_board[0].linear();
  o.base_orientation = Eigen::Quaterniond(R_wb * R_tb.transpose());
  BoardPoses out;
  out.poses = SimulateLog(truth, o);
  // The spin: its own stream, so that the poses are SimulateLog's for the seed.
  std::mt19937_64 rng(SplitMix64(o.seed ^ 0x5350494eull));
  std::uniform_real_distribution<double> spin(-options.board_spin, options.board_spin);
  for (size_t k = 0; k < out.poses.log.samples.size(); ++k) {
    io::MotionSample& s = out.poses.log.samples[k];
    const double angle = spin(rng) * std::numbers::pi / 180;
    const Eigen::Matrix3d turn =
        R_tb * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
        R_tb.transpose();
    const Eigen::Vector3d r = s.position + s.orientation * o.tool_offset;  // the board's centre
    s.orientation = Eigen::Quaterniond(s.orientation.toRotationMatrix() * turn).normalized();
    s.position = r - s.orientation * o.tool_offset;
    for (auto& p : s.pixels) p.reset();
    Eigen::Isometry3d world_from_tool = Eigen::Isometry3d::Identity();
    world_from_tool.linear() = s.orientation.toRotationMatrix();
    world_from_tool.translation() = s.position;
    out.world_from_board.push_back(world_from_tool * options.board_in_tool);
  }
  return out;
}

imaging::Image RenderBoardView(const geometry::Camera& cam, const board::Board& board,
                               const Eigen::Isometry3d& world_from_board,
                               const BoardSimulateOptions& options, uint64_t view_seed) {
  options.Check();
  imaging::TexturedPlane plane;
  const Eigen::Matrix3d R = world_from_board.linear();
  plane.origin = world_from_board.translation();
  plane.axis_x = R.col(0).normalized();
  plane.axis_y = R.col(1).normalized();
  plane.texture = std::make_shared<board::BoardTexture>(board, static_cast<float>(options.black),
                                                        static_cast<float>(options.white));
  plane.supersample = options.supersample;
  imaging::Scene scene;
  scene.background = options.background;
  if (options.occluder) {
    const Box& b = *options.occluder;
    imaging::Disk d;
    d.corner0 = world_from_board * Eigen::Vector3d(b.min.x(), b.min.y(), b.max.z());
    d.edge_u = R * Eigen::Vector3d(b.max.x() - b.min.x(), 0, 0);
    d.edge_v = R * Eigen::Vector3d(0, b.max.y() - b.min.y(), 0);
    d.thickness_m = b.max.z() - b.min.z();
    d.reflectance = options.occluder_reflectance;
    scene.disks.push_back(d);
  }
  const imaging::Frame frame(cam, scene, options.imaging, view_seed, &plane);
  const cv::Mat full = frame.Full();
  imaging::Image image;
  image.width = full.cols;
  image.height = full.rows;
  image.channels = 1;
  image.pixels.assign(full.data, full.data + full.total());
  return image;
}

}  // namespace vergence::calibration
