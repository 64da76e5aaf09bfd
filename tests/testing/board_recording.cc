#include "testing/board_recording.h"

#include <random>

#include "testing/rigs.h"
#include "vergence/calibration/simulate.h"
#include "vergence/geometry/camera.h"
#include "vergence/util/format.h"

namespace vergence::testing {

BoardRecording SimulateBoardRecording(int poses, int cameras, double noise_px, uint64_t seed) {
  constexpr double kMaxTiltDeg = 45.0, kDepthHalfM = 0.15, kBoxHalfM = 0.25;
  BoardRecording rec;
  const geometry::Rig paper = PaperRig();
  for (int i = 0; i < cameras; ++i) {
    geometry::Camera c = paper.cameras[i % 2];
    c.K << 1000, 0, 640, 0, 1000, 360, 0, 0, 1;
    c.width = 1280;
    c.height = 720;
    c.c.x() = 1.0;
    if (i == 2) {  // above the other two, looking down at the workspace
      c.name = "top";
      c.c = Eigen::Vector3d(1.0, 0.0, 0.35);
      const Eigen::Vector3d z = (-c.c).normalized();
      const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
      c.R.row(0) = x.transpose();
      c.R.row(1) = z.cross(x).transpose();
      c.R.row(2) = z.transpose();
    }
    rec.truth.cameras.push_back(c);
  }
  board::BoardOptions bo;
  bo.type = "charuco";
  bo.cols = 7;
  bo.rows = 5;
  bo.square = 0.035;
  rec.board = board::MakeBoard(bo);
  Eigen::Isometry3d& tb = rec.tool_from_board;
  tb = Eigen::Isometry3d::Identity();
  tb.linear() = (Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()) *
                 Eigen::AngleAxisd(-0.03, Eigen::Vector3d::UnitY()))
                    .toRotationMatrix();
  tb.translation() = Eigen::Vector3d(0.01, -0.02, 0.06);
  // The tool orientation that turns the board's z to +x and its y to +z (upright).
  Eigen::Matrix3d W_from_board;
  W_from_board.col(0) = Eigen::Vector3d(0, 1, 0);
  W_from_board.col(1) = Eigen::Vector3d(0, 0, 1);
  W_from_board.col(2) = Eigen::Vector3d(1, 0, 0);
  const Eigen::Quaterniond base(W_from_board * tb.linear().transpose());
  const Eigen::Vector3d centre_in_board(rec.board.width / 2, rec.board.height / 2, 0);
  const Eigen::Vector3d normal_in_tool = tb.linear() * Eigen::Vector3d::UnitZ();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> box(-kBoxHalfM, kBoxHalfM);
  std::normal_distribution<double> noise(0.0, noise_px);
  rec.log.num_cameras = cameras;
  rec.log.has_orientations = true;
  rec.log.source = "board_recording.csv";
  for (int k = 0; k < poses; ++k) {
    io::MotionSample m;
    m.t = 0.1 * k;
    m.orientation = calibration::RandomTilt(rng, kMaxTiltDeg, base);
    const Eigen::Vector3d target(kDepthHalfM / kBoxHalfM * box(rng), box(rng), box(rng));
    m.position = target - m.orientation * (tb * centre_in_board);
    m.pixels.assign(cameras, std::nullopt);
    for (int i = 0; i < cameras; ++i) {
      const geometry::Camera& cam = rec.truth.cameras[i];
      for (const board::BoardPoint& p : rec.board.points) {
        const Eigen::Vector3d r = m.position + m.orientation * (tb * p.position);
        if ((m.orientation * normal_in_tool).dot(cam.c - r) <= 0) continue;
        const std::optional<Eigen::Vector2d> uv = geometry::ProjectPixel(cam, r);
        if (!uv || uv->x() < 0 || uv->y() < 0 || uv->x() > cam.width || uv->y() > cam.height) {
          continue;
        }
        rec.observations.push_back({k, i, p.id, *uv + Eigen::Vector2d(noise(rng), noise(rng)), 0});
      }
    }
    rec.log.samples.push_back(std::move(m));
  }
  return rec;
}

std::string PointObservationsCsv(const std::vector<io::PointObservation>& observations) {
  std::string out = "idx,cam,point_id,u,v\n";
  for (const io::PointObservation& o : observations) {
    out += std::to_string(o.sample) + "," + std::to_string(o.camera) + "," +
           std::to_string(o.point) + "," + util::Format("%.4f", o.uv.x()) + "," +
           util::Format("%.4f", o.uv.y()) + "\n";
  }
  return out;
}

}  // namespace vergence::testing
