#include "vergence/calibration/simulate.h"

#include <cmath>
#include <numbers>
#include <random>

#include "vergence/calibration/handeye_baseline.h"
#include "vergence/geometry/camera.h"
#include "vergence/util/error.h"
#include "vergence/util/grid.h"

namespace vergence::calibration {
namespace {

Eigen::Vector3d RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(n(rng), n(rng), n(rng));
  } while (v.norm() < 1e-9);
  return v.normalized();
}

// One observation of `p_in_tool` at sample k in camera i, when it lies in front of the camera,
// inside its image and on the face of the board the camera sees (normal `n_in_tool`).
void ObserveOnTool(const geometry::Camera& cam, const Eigen::Vector3d& x,
                   const Eigen::Quaterniond& Q, const Eigen::Vector3d& p_in_tool,
                   const Eigen::Vector3d& n_in_tool, int k, int i, int id, double noise_px,
                   std::mt19937_64& rng, std::vector<io::PointObservation>* out) {
  const Eigen::Vector3d r = x + Q * p_in_tool;
  if ((Q * n_in_tool).dot(cam.c - r) <= 0) return;
  const std::optional<Eigen::Vector2d> uv = geometry::ProjectPixel(cam, r);
  if (!uv || uv->x() < 0 || uv->y() < 0 || uv->x() > cam.width || uv->y() > cam.height) return;
  std::normal_distribution<double> noise(0.0, noise_px);
  out->push_back({k, i, id, *uv + Eigen::Vector2d(noise(rng), noise(rng)), 0});
}

}  // namespace

BoardRecording SimulateBoardOnTool(const geometry::Rig& truth, const board::Board& board,
                                   const BoardSimulationOptions& options) {
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> box(-options.box_half_m, options.box_half_m);
  const Eigen::Isometry3d& tb = options.board_in_tool;
  Eigen::Matrix3d W_from_board;
  W_from_board.col(0) = Eigen::Vector3d(0, 1, 0);
  W_from_board.col(1) = Eigen::Vector3d(0, 0, 1);
  W_from_board.col(2) = Eigen::Vector3d(1, 0, 0);
  const Eigen::Quaterniond base(W_from_board * tb.linear().transpose());
  const Eigen::Vector3d centre_in_board(board.width / 2, board.height / 2, 0);
  const Eigen::Vector3d normal_in_tool = tb.linear() * Eigen::Vector3d::UnitZ();
  BoardRecording rec;
  rec.log.num_cameras = static_cast<int>(truth.cameras.size());
  rec.log.has_orientations = true;
  rec.log.source = "sim.csv";
  for (const Eigen::Vector3d& c : MarkerCorners(options.marker_side_m)) {
    rec.marker_corners_in_tool.push_back(tb * (centre_in_board + c));
  }
  for (int k = 0; k < options.poses; ++k) {
    io::MotionSample m;
    m.t = 0.1 * k;
    m.orientation = RandomTilt(rng, options.max_tilt_deg, base);
    const Eigen::Vector3d target =
        options.centre +
        Eigen::Vector3d(options.depth_half_m / options.box_half_m * box(rng), box(rng), box(rng));
    m.position = target - m.orientation * (tb * centre_in_board);
    m.pixels.assign(truth.cameras.size(), std::nullopt);
    rec.log.samples.push_back(m);
    Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
    tool.linear() = m.orientation.toRotationMatrix();
    tool.translation() = m.position;
    rec.board_in_W.push_back(tool * tb);
    for (int i = 0; i < static_cast<int>(truth.cameras.size()); ++i) {
      for (const board::BoardPoint& p : board.points) {
        ObserveOnTool(truth.cameras[i], m.position, m.orientation, tb * p.position, normal_in_tool,
                      k, i, p.id, options.noise_px, rng, &rec.board_points);
      }
      for (int c = 0; c < 4; ++c) {
        ObserveOnTool(truth.cameras[i], m.position, m.orientation, rec.marker_corners_in_tool[c],
                      normal_in_tool, k, i, c, options.noise_px, rng, &rec.marker_corners);
      }
    }
  }
  return rec;
}

Eigen::Quaterniond RandomTilt(std::mt19937_64& rng, double max_tilt_deg,
                              const Eigen::Quaterniond& base) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double angle = max_tilt_deg * std::numbers::pi / 180.0 * unit(rng);
  return Eigen::AngleAxisd(angle, RandomUnit(rng)) * base;
}

void SimulateOptions::Check() const {
  Require(plan != nullptr || samples >= 1, Param("samples") + ": must be >= 1");
  for (int k = 0; k < 3; ++k) {
    Require(std::isfinite(box_min[k]) && std::isfinite(box_max[k]) && box_min[k] <= box_max[k],
            Param("box") + ": each range A:B needs finite A <= B (metres)");
  }
  Require(std::isfinite(noise_px) && noise_px >= 0, Param("noise_px") + ": must be >= 0");
  Require(outlier_fraction >= 0 && outlier_fraction <= 1,
          Param("outliers") + ": FRACTION must be within [0, 1]");
  Require(std::isfinite(outlier_min_px) && std::isfinite(outlier_max_px) && outlier_min_px >= 0 &&
              outlier_min_px <= outlier_max_px,
          Param("outliers") + ": need 0 <= MIN_PX <= MAX_PX");
  Require(drop_fraction >= 0 && drop_fraction <= 1,
          Param("drop") + ": FRACTION must be within [0, 1]");
  Require(tool_offset.allFinite(), Param("tool_offset") + ": must be finite");
  Require(std::isfinite(max_tilt_deg) && max_tilt_deg >= 0 && max_tilt_deg <= 180,
          "max tilt must be within [0, 180] degrees");
}

Box ParseBox(const std::string& text, const std::string& flag) {
  Box box;
  bool seen[3] = {false, false, false};
  for (const std::string& part : Split(text, ',')) {
    const size_t eq = part.find('=');
    Require(eq == 1 && (part[0] == 'x' || part[0] == 'y' || part[0] == 'z'),
            flag + ": expected x=A:B,y=C:D,z=E:F (metres), got '" + text + "'");
    const int axis = part[0] - 'x';
    const std::vector<std::string> ab = Split(part.substr(2), ':');
    Require(ab.size() == 2,
            flag + ": expected " + std::string(1, part[0]) + "=A:B, got '" + part + "'");
    box.min[axis] = ParseDouble(ab[0], flag + " " + std::string(1, part[0]));
    box.max[axis] = ParseDouble(ab[1], flag + " " + std::string(1, part[0]));
    Require(box.min[axis] <= box.max[axis], flag + ": need A <= B in '" + part + "'");
    Require(!seen[axis], flag + ": axis " + std::string(1, part[0]) + " is given twice");
    seen[axis] = true;
  }
  Require(seen[0] && seen[1] && seen[2], flag + ": give all three axes, x=A:B,y=C:D,z=E:F");
  return box;
}

SimulatedLog SimulateLog(const geometry::Rig& truth, const SimulateOptions& options) {
  options.Check();
  for (const geometry::Camera& cam : truth.cameras) {
    Require(cam.has_extrinsics && cam.has_intrinsics,
            "the true rig needs K, R and c for every camera (camera '" + cam.name + "')");
  }
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int n_cam = static_cast<int>(truth.cameras.size());
  const bool oriented = options.orientations || (options.plan && options.plan->has_orientations);
  const int n = options.plan ? static_cast<int>(options.plan->samples.size()) : options.samples;

  SimulatedLog out;
  out.log.num_cameras = n_cam;
  out.log.has_orientations = oriented;
  out.log.source = "simulated";
  for (int s = 0; s < n; ++s) {
    io::MotionSample sample;
    sample.t = s * options.sample_period_s;
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    Eigen::Vector3d r;
    if (options.plan) {
      const io::MotionSample& p = options.plan->samples[s];
      sample.t = p.t;
      if (options.plan->has_orientations) q = p.orientation;
      r = p.position + q * options.tool_offset;
    } else {
      for (int k = 0; k < 3; ++k) {
        r[k] = options.box_min[k] + (options.box_max[k] - options.box_min[k]) * unit(rng);
      }
      if (oriented) {
        q = RandomTilt(rng, options.max_tilt_deg, options.base_orientation);
      }
    }
    sample.orientation = q;
    sample.position = oriented ? Eigen::Vector3d(r - q * options.tool_offset) : r;
    sample.pixels.resize(n_cam);
    std::vector<uint8_t> glitch(n_cam, 0);
    for (int i = 0; i < n_cam; ++i) {
      // Draw every random number whatever happens, so that a sample's noise does not depend on
      // the visibility of earlier ones.
      const double nu = noise(rng), nv = noise(rng);
      const double u_glitch = unit(rng), u_len = unit(rng), u_dir = unit(rng), u_drop = unit(rng);
      const geometry::Camera& cam = truth.cameras[i];
      if (!geometry::IsVisible(cam, r)) continue;
      if (u_drop < options.drop_fraction) continue;
      Eigen::Vector2d uv = *geometry::ProjectPixel(cam, r);
      uv += options.noise_px * Eigen::Vector2d(nu, nv);
      if (u_glitch < options.outlier_fraction) {
        const double len =
            options.outlier_min_px + (options.outlier_max_px - options.outlier_min_px) * u_len;
        uv += len * Eigen::Vector2d(std::cos(2 * std::numbers::pi * u_dir),
                                    std::sin(2 * std::numbers::pi * u_dir));
        glitch[i] = 1;
      }
      sample.pixels[i] = uv;
    }
    out.log.samples.push_back(std::move(sample));
    out.tracked_points.push_back(r);
    out.glitch.push_back(std::move(glitch));
  }
  return out;
}

geometry::Rig PerturbRigRandomly(const geometry::Rig& rig, double angle_deg, double shift_m,
                                 uint64_t seed) {
  std::mt19937_64 rng(seed);
  geometry::Rig out = rig;
  for (geometry::Camera& cam : out.cameras) {
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(angle_deg * std::numbers::pi / 180.0, RandomUnit(rng)).toRotationMatrix();
    cam.R = cam.R * turn;  // camera axes turned in W
    cam.c += shift_m * RandomUnit(rng);
  }
  return out;
}

double RotationErrorDeg(const geometry::Camera& estimate, const geometry::Camera& truth) {
  const Eigen::AngleAxisd d(Eigen::Matrix3d(estimate.R * truth.R.transpose()));
  return std::abs(d.angle()) * 180.0 / std::numbers::pi;
}

double CentreError(const geometry::Camera& estimate, const geometry::Camera& truth) {
  return (estimate.c - truth.c).norm();
}

}  // namespace vergence::calibration
