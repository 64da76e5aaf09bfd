#include "testing/board_recording.h"

#include "testing/rigs.h"
#include "vergence/calibration/simulate.h"
#include "vergence/geometry/camera.h"
#include "vergence/util/format.h"

namespace vergence::testing {

BoardRecording SimulateBoardRecording(int poses, int cameras, double noise_px, uint64_t seed) {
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
  // The poses and pixels: the board-on-tool simulation of the accuracy evidence.
  calibration::BoardSimulationOptions so;
  so.design.poses = poses;
  so.noise_px = noise_px;
  so.board_in_tool = tb;
  so.design.seed = seed;
  calibration::BoardRecording sim = calibration::SimulateBoardOnTool(rec.truth, rec.board, so);
  rec.log = std::move(sim.log);
  rec.log.source = "board_recording.csv";
  rec.observations = std::move(sim.board_points);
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
