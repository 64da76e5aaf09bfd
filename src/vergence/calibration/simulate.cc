#include "vergence/calibration/simulate.h"

#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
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

// The robot's motion over time: the tracked point r(t) and the tool orientation q(t).
class Motion {
 public:
  Motion(const SimulateOptions& o, std::mt19937_64& rng, int n, bool oriented)
      : o_(o), oriented_(oriented) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    if (o.speed_m_s > 0) {
      const double ratio[3] = {1.0, 1.37, 1.83};
      for (int a = 0; a < 3; ++a) {
        omega_[a] = ratio[a] * (0.9 + 0.2 * unit(rng));
        phase_[a] = 2 * std::numbers::pi * unit(rng);
        nu_[a] = ratio[2 - a] * (0.6 + 0.2 * unit(rng));
        psi_[a] = 2 * std::numbers::pi * unit(rng);
      }
      // Scale the frequencies so that the mean speed over the log is speed_m_s.
      const double duration = std::max(1.0, n * o.sample_period_s);
      const int steps = 2000;
      double length = 0;
      Eigen::Vector3d prev = Point(0.0);
      for (int j = 1; j <= steps; ++j) {
        const Eigen::Vector3d p = Point(duration * j / steps);
        length += (p - prev).norm();
        prev = p;
      }
      const double scale = o.speed_m_s * duration / length;
      for (int a = 0; a < 3; ++a) {
        omega_[a] *= scale;
        nu_[a] *= scale;
      }
    } else {
      // Stop-and-go: the random poses of the default log.
      for (int s = 0; s < n; ++s) {
        Eigen::Vector3d r;
        for (int k = 0; k < 3; ++k) r[k] = o.box_min[k] + (o.box_max[k] - o.box_min[k]) * unit(rng);
        points_.push_back(r);
        turns_.push_back(oriented ? RandomTilt(rng, o.max_tilt_deg, o.base_orientation)
                                  : Eigen::Quaterniond::Identity());
      }
    }
  }

  Eigen::Vector3d Point(double t) const {
    if (o_.speed_m_s > 0) {
      Eigen::Vector3d r;
      for (int a = 0; a < 3; ++a) {
        const double centre = 0.5 * (o_.box_min[a] + o_.box_max[a]);
        const double half = 0.5 * (o_.box_max[a] - o_.box_min[a]);
        r[a] = centre + half * std::sin(omega_[a] * t + phase_[a]);
      }
      return r;
    }
    const auto [k, s] = Segment(t);
    return (1 - s) * points_[k] + s * points_[k + 1];
  }

  Eigen::Quaterniond Orientation(double t) const {
    if (!oriented_) return Eigen::Quaterniond::Identity();
    if (o_.speed_m_s > 0) {
      Eigen::Vector3d rho;
      const double amp = o_.max_tilt_deg * std::numbers::pi / 180.0 / std::sqrt(3.0);
      for (int a = 0; a < 3; ++a) rho[a] = amp * std::sin(nu_[a] * t + psi_[a]);
      const double angle = rho.norm();
      const Eigen::Quaterniond turn =
          angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, rho / angle))
                    : Eigen::Quaterniond::Identity();
      return (turn * o_.base_orientation).normalized();
    }
    const auto [k, s] = Segment(t);
    return turns_[k].slerp(s, turns_[k + 1]);
  }

 private:
  // Stop-and-go: the pose before t and the blend towards the next one (0 while still).
  std::pair<int, double> Segment(double t) const {
    const int last = static_cast<int>(points_.size()) - 1;
    if (last <= 0) return {0, 0.0};
    const double u = t / o_.sample_period_s;
    if (u <= 0) return {0, 0.0};
    if (u >= last) return {last - 1, 1.0};
    const int k = static_cast<int>(std::floor(u));
    const double x = std::clamp((u - k - 0.25) / 0.5, 0.0, 1.0);
    return {k, x * x * x * (10 + x * (-15 + 6 * x))};
  }

  const SimulateOptions& o_;
  bool oriented_;
  double omega_[3] = {0, 0, 0}, phase_[3] = {0, 0, 0}, nu_[3] = {0, 0, 0}, psi_[3] = {0, 0, 0};
  std::vector<Eigen::Vector3d> points_;
  std::vector<Eigen::Quaterniond> turns_;
};

}  // namespace

void BoardPoseOptions::Check() const {
  Require(poses >= 1, Param("poses") + ": must be >= 1");
  Require(std::isfinite(max_tilt_deg) && max_tilt_deg >= 0 && max_tilt_deg < 90,
          Param("max_tilt_deg") + ": expected 0 to 90 degrees (the board must face the cameras)");
  Require(std::isfinite(near) && std::isfinite(far) && near > 0 && near <= far,
          Param("near") + " and " + Param("far") +
              ": expected 0 < near <= far (fractions of the "
              "working distance)");
  Require(std::isfinite(distance_m) && distance_m >= 0,
          Param("distance_m") + ": must be >= 0 (metres; 0: from the rig)");
  Require(std::isfinite(image_margin_px) && image_margin_px >= 0,
          Param("image_margin_px") + ": must be >= 0");
  Require(std::isfinite(spin_deg) && spin_deg >= 0 && spin_deg <= 180,
          Param("spin_deg") + ": expected 0 to 180 degrees");
  Require(std::isfinite(sample_period_s) && sample_period_s > 0,
          Param("sample_period") + ": must be > 0 (seconds)");
  if (reach) {
    for (int k = 0; k < 3; ++k) {
      Require(std::isfinite(reach->min[k]) && std::isfinite(reach->max[k]) &&
                  reach->min[k] <= reach->max[k],
              Param("reach") + ": each range A:B needs finite A <= B (metres)");
    }
  }
}

namespace {

// The view frame of a rig: the cameras' mean centre and their mean axes (rows of R).
struct ViewFrame {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), x, y, z, down;
  double tan_x = 0, tan_y = 0;  // the widest camera's half field of view
};

ViewFrame ViewFrameOf(const geometry::Rig& rig) {
  ViewFrame f;
  Eigen::Vector3d x = Eigen::Vector3d::Zero(), z = Eigen::Vector3d::Zero();
  f.down.setZero();
  for (const geometry::Camera& cam : rig.cameras) {
    f.centre += cam.c / rig.cameras.size();
    x += cam.R.row(0).transpose();
    f.down += cam.R.row(1).transpose();
    z += cam.R.row(2).transpose();
    f.tan_x = std::max(f.tan_x, 0.5 * cam.width / cam.K(0, 0));
    f.tan_y = std::max(f.tan_y, 0.5 * cam.height / cam.K(1, 1));
  }
  f.z = z.normalized();
  f.x = (x - x.dot(f.z) * f.z).normalized();
  f.y = f.z.cross(f.x);
  f.down.normalize();
  return f;
}

// The working distance along the view axis (BoardPoseOptions: distance_m, the reach box's
// centre, or the point nearest every optical axis).
double WorkingDistance(const geometry::Rig& rig, const ViewFrame& f, const BoardPoseOptions& o) {
  if (o.distance_m > 0) return o.distance_m;
  if (o.reach) return (0.5 * (o.reach->min + o.reach->max) - f.centre).dot(f.z);
  // Σ (I − a aᵀ) p = Σ (I − a aᵀ) c over the optical axes (c, a).
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const geometry::Camera& cam : rig.cameras) {
    const Eigen::Vector3d a = cam.R.row(2).transpose();
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - a * a.transpose();
    A += P;
    rhs += P * cam.c;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double d = svd.singularValues()(2) > 1e-3 * svd.singularValues()(0)
                       ? (svd.solve(rhs) - f.centre).dot(f.z)
                       : NAN;
  Require(std::isfinite(d) && d > 0,
          Param("distance_m") +
              ": the cameras' optical axes do not meet in front of them; give "
              "the working distance or a reach box");
  return d;
}

// Every point of the board at `W_from_board` seen by every camera (rule 1).
bool SeenWhole(const geometry::Rig& rig, const board::Board& board,
               const Eigen::Isometry3d& W_from_board, double margin_px) {
  const Eigen::Vector3d normal = W_from_board.linear().col(2);
  for (const geometry::Camera& cam : rig.cameras) {
    for (const board::BoardPoint& p : board.points) {
      const Eigen::Vector3d r = W_from_board * p.position;
      if (normal.dot(cam.c - r) <= 0 || !geometry::IsVisible(cam, r, margin_px)) return false;
    }
  }
  return true;
}

// The k-th point (k >= 1) of the Kronecker sequence in [0, 1)^5 with the generalised golden
// ratio φ₅ (the root of x⁶ = x + 1 above 1), shifted by `shift`.
std::array<double, 5> Kronecker5(int k, const std::array<double, 5>& shift) {
  double phi = 1.2;
  for (int i = 0; i < 50; ++i) phi = std::pow(1 + phi, 1.0 / 6);
  std::array<double, 5> u;
  double alpha = 1;
  for (int j = 0; j < 5; ++j) {
    alpha /= phi;
    u[j] = std::fmod(shift[j] + k * alpha, 1.0);
  }
  return u;
}

}  // namespace

BoardPoses DesignBoardPoses(const geometry::Rig& rig, const board::Board& board,
                            const Eigen::Isometry3d& board_in_tool,
                            const BoardPoseOptions& options) {
  options.Check();
  Require(!rig.cameras.empty(), "the board's poses need a rig with cameras");
  for (const geometry::Camera& cam : rig.cameras) {
    Require(cam.has_extrinsics && cam.has_intrinsics && cam.width > 0 && cam.height > 0,
            "the board's poses need K, R, c and the image size of every camera (camera '" +
                cam.name + "')");
  }
  const ViewFrame f = ViewFrameOf(rig);
  const double D = WorkingDistance(rig, f, options);
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::array<double, 5> shift;
  for (double& s : shift) s = unit(rng);
  const Eigen::Vector3d centre_in_board(board.width / 2, board.height / 2, 0);
  const Eigen::Isometry3d tool_from_board = board_in_tool;
  BoardPoses out;
  out.poses.log.num_cameras = static_cast<int>(rig.cameras.size());
  out.poses.log.has_orientations = true;
  out.poses.log.source = "designed";
  for (int k = 0; k < options.poses; ++k) {
    const std::array<double, 5> u = Kronecker5(k + 1, shift);
    const double d = D * (options.near + (options.far - options.near) * u[2]);
    const Eigen::Vector3d lateral = (2 * u[0] - 1) * f.tan_x * f.x + (2 * u[1] - 1) * f.tan_y * f.y;
    const double phi = 2 * std::numbers::pi * u[4];
    const double spin = (2 * unit(rng) - 1) * options.spin_deg * std::numbers::pi / 180;
    // The board's pose in W with its centre at lateral fraction s and the tilt `tilt` (rad).
    const auto pose_at = [&](double s, double tilt) {
      Eigen::Vector3d r = f.centre + d * (f.z + s * lateral);
      if (options.reach) r = r.cwiseMax(options.reach->min).cwiseMin(options.reach->max);
      const Eigen::Vector3d z = (f.centre - r).normalized();
      Eigen::Vector3d y = -f.down - (-f.down).dot(z) * z;
      if (y.norm() < 1e-9) y = z.unitOrthogonal();
      y.normalize();
      Eigen::Matrix3d R;
      R.col(0) = y.cross(z);
      R.col(1) = y;
      R.col(2) = z;
      const Eigen::Vector3d axis = std::cos(phi) * R.col(0) + std::sin(phi) * R.col(1);
      R = Eigen::AngleAxisd(tilt, axis).toRotationMatrix() * R *
          Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      Eigen::Isometry3d W_from_board = Eigen::Isometry3d::Identity();
      W_from_board.linear() = R;
      W_from_board.translation() = r - R * centre_in_board;
      return W_from_board;
    };
    double tilt = options.max_tilt_deg * std::numbers::pi / 180 * (1 + u[3]) / 2;
    const double m = options.image_margin_px;
    const double first_tilt = tilt;
    Eigen::Isometry3d W_from_board = pose_at(1.0, tilt);
    bool whole = SeenWhole(rig, board, W_from_board, m);
    for (int halving = 0; !whole && halving <= 3; ++halving, tilt /= 2) {
      if (!SeenWhole(rig, board, pose_at(0.0, tilt), m)) continue;
      double lo = 0, hi = 1;  // seen whole at lo, not at hi
      for (int i = 0; i < 30; ++i) {
        const double mid = 0.5 * (lo + hi);
        (SeenWhole(rig, board, pose_at(mid, tilt), m) ? lo : hi) = mid;
      }
      W_from_board = pose_at(lo, tilt);
      whole = true;
    }
    if (!whole) {  // as near the view's axis as the reach allows
      W_from_board = pose_at(0.0, first_tilt);
      ++out.partly_seen;
    }
    const Eigen::Isometry3d W_from_tool = W_from_board * tool_from_board.inverse();
    io::MotionSample sample;
    sample.t = options.sample_period_s * k;
    sample.orientation = Eigen::Quaterniond(W_from_tool.linear()).normalized();
    sample.position = W_from_tool.translation();
    sample.pixels.assign(rig.cameras.size(), std::nullopt);
    out.poses.log.samples.push_back(sample);
    out.poses.tracked_points.push_back(W_from_board * centre_in_board);
    out.poses.glitch.push_back(std::vector<uint8_t>(rig.cameras.size(), 0));
    out.world_from_board.push_back(W_from_board);
  }
  return out;
}

BoardRecording SimulateBoardOnTool(const geometry::Rig& truth, const board::Board& board,
                                   const BoardSimulationOptions& options) {
  const Eigen::Isometry3d& tb = options.board_in_tool;
  const BoardPoses design = DesignBoardPoses(truth, board, tb, options.design);
  // The pixel noise: its own stream, so that the poses are the design's for the seed.
  std::mt19937_64 rng(options.design.seed ^ 0x4e4f495345ull);
  const Eigen::Vector3d centre_in_board(board.width / 2, board.height / 2, 0);
  const Eigen::Vector3d normal_in_tool = tb.linear() * Eigen::Vector3d::UnitZ();
  BoardRecording rec;
  rec.log = design.poses.log;
  rec.log.source = "sim.csv";
  rec.board_in_W = design.world_from_board;
  rec.partly_seen = design.partly_seen;
  for (const Eigen::Vector3d& c : MarkerCorners(options.marker_side_m)) {
    rec.marker_corners_in_tool.push_back(tb * (centre_in_board + c));
  }
  for (int k = 0; k < static_cast<int>(rec.log.samples.size()); ++k) {
    const io::MotionSample& m = rec.log.samples[k];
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
  Require(std::isfinite(sample_period_s) && sample_period_s > 0,
          Param("sample_period") + ": must be > 0 (seconds)");
  Require(std::isfinite(trajectory_rate_hz) && trajectory_rate_hz >= 0,
          Param("trajectory_rate") + ": must be >= 0 (Hz)");
  Require(std::isfinite(speed_m_s) && speed_m_s >= 0, Param("speed") + ": must be >= 0 (m/s)");
  Require(std::isfinite(time_offset_s), Param("time_offset") + ": must be finite (seconds)");
  const bool moving = speed_m_s > 0 || time_offset_s != 0;
  Require(trajectory_rate_hz > 0 || !moving, Param("speed") + " and " + Param("time_offset") +
                                                 " need a robot trajectory (" +
                                                 Param("trajectory_rate") + " > 0)");
  Require(trajectory_rate_hz == 0 || plan == nullptr,
          Param("trajectory_rate") + ": a simulated trajectory does not follow a plan");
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
  const bool timed = options.trajectory_rate_hz > 0;
  std::optional<Motion> motion;
  if (timed) {
    motion.emplace(options, rng, n, oriented);
    const double pad = 0.3 + std::abs(options.time_offset_s);
    const double t_end = (n - 1) * options.sample_period_s + pad;
    const double dt = 1.0 / options.trajectory_rate_hz;
    for (int j = 0;; ++j) {
      const double t = -pad + j * dt;
      if (t > t_end) break;
      const Eigen::Quaterniond q = motion->Orientation(t);
      out.trajectory.t.push_back(t);
      out.trajectory.positions.push_back(motion->Point(t) - q * options.tool_offset);
      out.trajectory.orientations.push_back(q);
    }
    out.trajectory.source = "simulated";
  }
  for (int s = 0; s < n; ++s) {
    io::MotionSample sample;
    sample.t = s * options.sample_period_s;
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    Eigen::Vector3d r;
    if (timed) {
      // The image sees the tool at t + δ; the log holds the pose at its stamp t.
      const double seen = sample.t + options.time_offset_s;
      r = motion->Point(seen);
      q = motion->Orientation(seen);
      const Eigen::Quaterniond q_log = motion->Orientation(sample.t);
      sample.orientation = q_log;
      sample.position = oriented
                            ? Eigen::Vector3d(motion->Point(sample.t) - q_log * options.tool_offset)
                            : motion->Point(sample.t);
    } else if (options.plan) {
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
    if (!timed) {
      sample.orientation = q;
      sample.position = oriented ? Eigen::Vector3d(r - q * options.tool_offset) : r;
    }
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
