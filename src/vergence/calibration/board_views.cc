#include "vergence/calibration/board_views.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/calib3d.hpp>

#include "vergence/calibration/problem.h"
#include "vergence/calibration/reprojection_error.h"
#include "vergence/geometry/camera.h"
#include "vergence/geometry/rig_parameter.h"
#include "vergence/util/error.h"
#include "vergence/util/units.h"

namespace vergence::calibration {
namespace {

using internal::CamState;
using internal::kRayleighMedian;

// The fewest points of one view that solvePnP (IPPE) places the board from.
constexpr int kMinPnPPoints = 4;

struct BoardPose {
  double q[4] = {1, 0, 0, 0};  // W_from_board (w, x, y, z)
  double t[3] = {0, 0, 0};     // the board origin in W (m)
  bool set = false;
  Eigen::Isometry3d Iso() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    return T;
  }
  void Set(const Eigen::Isometry3d& T) {
    const Eigen::Quaterniond qq(T.linear());
    q[0] = qq.w();
    q[1] = qq.x();
    q[2] = qq.y();
    q[3] = qq.z();
    for (int j = 0; j < 3; ++j) t[j] = T.translation()[j];
    set = true;
  }
};

// cam_from_board of one view by solvePnP (IPPE, the planar board), or nullopt.
std::optional<Eigen::Isometry3d> ViewPose(const CalibrationData& data, const CamState& cs,
                                          const std::vector<int>& obs) {
  if (static_cast<int>(obs.size()) < kMinPnPPoints) return std::nullopt;
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (int k : obs) {
    const CalibrationObservation& o = data.observations[k];
    const Eigen::Vector3d& X = data.board_points[o.point];
    object.emplace_back(X.x(), X.y(), X.z());
    image.emplace_back(o.uv.x(), o.uv.y());
  }
  const Eigen::Matrix3d K = cs.K();
  cv::Mat Kcv(3, 3, CV_64F), dist(1, 8, CV_64F), rvec, tvec;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) Kcv.at<double>(a, b) = K(a, b);
  const std::array<double, 8> d8 = cs.Dist8();
  for (int j = 0; j < 8; ++j) dist.at<double>(j) = d8[j];
  try {
    if (!cv::solvePnP(object, image, Kcv, dist, rvec, tvec, false, cv::SOLVEPNP_IPPE)) {
      return std::nullopt;
    }
  } catch (const cv::Exception&) {
    return std::nullopt;  // degenerate (collinear) points
  }
  cv::Mat Rcv;
  cv::Rodrigues(rvec, Rcv);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) T.linear()(a, b) = Rcv.at<double>(a, b);
    T.translation()[a] = tvec.at<double>(a);
  }
  if (!T.matrix().allFinite()) return std::nullopt;
  return T;
}

// The rotation nearest (Frobenius) to the sum of `Rs`: their chordal mean.
Eigen::Matrix3d ChordalMean(const std::vector<Eigen::Matrix3d>& Rs) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const Eigen::Matrix3d& R : Rs) S += R;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

struct Problem {
  std::unique_ptr<ceres::Problem> problem;
  int residuals = 0;
};

// The problem over the observations marked in `use`.
Problem Build(const CalibrationData& data, std::vector<CamState>* cams,
              std::vector<BoardPose>* poses, const std::vector<uint8_t>& use, Loss loss,
              double scale) {
  Problem p;
  p.problem = std::make_unique<ceres::Problem>();
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
  for (size_t k = 0; k < data.observations.size(); ++k) {
    if (!use[k]) continue;
    const CalibrationObservation& o = data.observations[k];
    CamState& cs = (*cams)[o.camera];
    BoardPose& bp = (*poses)[o.sample];
    p.problem->AddResidualBlock(BoardReprojectionError::Create(o.uv, origin, identity, cs.skew,
                                                               cs.k456, data.board_points[o.point]),
                                internal::MakeLoss(loss, scale), cs.q, cs.c, cs.k, cs.d, bp.q,
                                bp.t);
    p.residuals += 2;
  }
  for (size_t i = 0; i < cams->size(); ++i) {
    CamState& cs = (*cams)[i];
    if (!p.problem->HasParameterBlock(cs.q)) continue;
    p.problem->SetManifold(cs.q, new RotationManifold);
    if (i == 0) {
      p.problem->SetParameterBlockConstant(cs.q);
      p.problem->SetParameterBlockConstant(cs.c);
    }
    if (!cs.free_k) p.problem->SetParameterBlockConstant(cs.k);
    if (!cs.free_d) {
      p.problem->SetParameterBlockConstant(cs.d);
    } else {
      std::vector<int> fixed;
      for (int j = 0; j < 5; ++j) {
        if (!cs.free_dist[j]) fixed.push_back(j);
      }
      if (!fixed.empty()) p.problem->SetManifold(cs.d, new ceres::SubsetManifold(5, fixed));
    }
  }
  for (BoardPose& bp : *poses) {
    if (p.problem->HasParameterBlock(bp.q)) p.problem->SetManifold(bp.q, new RotationManifold);
  }
  return p;
}

ceres::Solver::Summary Solve(ceres::Problem* problem, const CalibrateOptions& options) {
  ceres::Solver::Options so = internal::SolverOptions(options.max_iterations, options.threads);
  // The board poses (6 an image) are eliminated by the Schur complement.
  so.linear_solver_type = ceres::DENSE_SCHUR;
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
  return summary;
}

Eigen::Vector2d ResidualOf(const CalibrationData& data, const std::vector<CamState>& cams,
                           const std::vector<BoardPose>& poses, const CalibrationObservation& o) {
  const geometry::Camera cam = cams[o.camera].ToCamera();
  const Eigen::Vector3d r = poses[o.sample].Iso() * data.board_points[o.point];
  const std::optional<Eigen::Vector2d> uv = geometry::ProjectPixel(cam, r);
  if (!uv) return Eigen::Vector2d::Constant(1e9);
  return *uv - o.uv;
}

// Places every image's board (from the first camera's view where it has one, else through
// another camera's pose) and every camera relative to the first.
void Initialise(const CalibrationData& data, const std::vector<std::vector<std::vector<int>>>& obs,
                std::vector<CamState>* cams, std::vector<BoardPose>* poses,
                const std::string& src) {
  const int nc = static_cast<int>(cams->size());
  const int ni = static_cast<int>(poses->size());
  // view[i][k]: camera i's cam_from_board in image k.
  std::vector<std::vector<std::optional<Eigen::Isometry3d>>> view(nc);
  for (int i = 0; i < nc; ++i) {
    view[i].resize(ni);
    for (int k = 0; k < ni; ++k) view[i][k] = ViewPose(data, (*cams)[i], obs[i][k]);
  }
  std::vector<Eigen::Isometry3d> cam_from_W(nc, Eigen::Isometry3d::Identity());
  for (int i = 1; i < nc; ++i) {
    std::vector<Eigen::Matrix3d> Rs;
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    for (int k = 0; k < ni; ++k) {
      if (!view[0][k] || !view[i][k]) continue;
      const Eigen::Isometry3d T = *view[i][k] * view[0][k]->inverse();
      Rs.push_back(T.linear());
      t += T.translation();
    }
    Require(!Rs.empty(),
            "camera '" + (*cams)[i].name + "' never sees the board in an image where camera '" +
                (*cams)[0].name + "' (the first, whose frame the rig is given in) sees it too (" +
                std::to_string(kMinPnPPoints) +
                " points or more of the board in both): its pose relative to '" + (*cams)[0].name +
                "' cannot be found; record images where both cameras see the board",
            src);
    cam_from_W[i].linear() = ChordalMean(Rs);
    cam_from_W[i].translation() = t / static_cast<double>(Rs.size());
    (*cams)[i].SetPose(cam_from_W[i].linear(),
                       -cam_from_W[i].linear().transpose() * cam_from_W[i].translation());
  }
  (*cams)[0].SetPose(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  for (int k = 0; k < ni; ++k) {
    for (int i = 0; i < nc; ++i) {
      if (!view[i][k]) continue;
      (*poses)[k].Set(cam_from_W[i].inverse() * *view[i][k]);
      break;
    }
  }
}

}  // namespace

CalibrationData FromBoardViews(const board::Board& board,
                               const std::vector<io::PointObservation>& observations,
                               const std::string& observations_source,
                               const std::string& board_source, int num_cameras, int num_images) {
  CalibrationData d;
  d.num_cameras = num_cameras;
  d.positions.assign(num_images, Eigen::Vector3d::Zero());
  internal::SetBoardObservations(board, observations, observations_source, board_source, &d);
  for (const CalibrationObservation& o : d.observations) {
    Require(o.camera >= 0 && o.camera < num_cameras && o.sample >= 0 && o.sample < num_images,
            "internal: a board observation is out of range", observations_source);
  }
  return d;
}

BoardViewsSummary CalibrateBoardViews(const CalibrationData& data, const geometry::Rig& init,
                                      const CalibrateOptions& options,
                                      const std::string& init_source) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  options.Check();
  const std::string& src = data.source;
  const int nc = data.num_cameras;
  const int ni = static_cast<int>(data.positions.size());
  Require(!data.board_points.empty(), "internal: CalibrateBoardViews needs a board", src);
  Require(static_cast<int>(init.cameras.size()) == nc,
          "the rig has " + std::to_string(init.cameras.size()) + " camera" +
              (init.cameras.size() == 1 ? "" : "s") + " but the observations '" + src + "' have " +
              std::to_string(nc) + " (cam 0.." + std::to_string(nc - 1) +
              "); give a rig with one camera per observed camera, in the same order",
          init_source, 0, "cameras");
  BoardViewsSummary result;
  CalibrateSummary& out = result.calibration;
  out.refine = options.refine.value_or(Refine::kIntrinsics);
  out.loss = options.loss;
  out.loss_scale_px = options.loss_scale_px;
  out.cameras.resize(nc);
  std::vector<CamState> cams(nc);
  for (int i = 0; i < nc; ++i) {
    const geometry::Camera& ic = init.cameras[i];
    Require(ic.has_intrinsics,
            "camera '" + ic.name +
                "' has no intrinsics: without robot poses the calibration starts from each "
                "camera's nominal K and image size (e.g. the focal length in pixels from the lens "
                "and sensor, the principal point at the image centre)",
            init_source, 0, "cameras[" + std::to_string(i) + "]");
    CamState& cs = cams[i];
    cs.name = ic.name;
    cs.SetIntrinsics(ic);
    cs.initialisation = "pnp";
    cs.free_k = out.refine == Refine::kIntrinsics || out.refine == Refine::kAll;
    cs.free_d = out.refine == Refine::kDistortion || out.refine == Refine::kAll;
  }
  internal::CheckBoardViews(data, cams, out.refine, src);
  // obs[i][k]: the observations of camera i in image k.
  std::vector<std::vector<std::vector<int>>> obs(nc, std::vector<std::vector<int>>(ni));
  for (size_t k = 0; k < data.observations.size(); ++k) {
    const CalibrationObservation& o = data.observations[k];
    obs[o.camera][o.sample].push_back(static_cast<int>(k));
  }
  std::vector<BoardPose> poses(ni);
  Initialise(data, obs, &cams, &poses, src);
  // Observations of images whose board could not be placed stay out.
  std::vector<uint8_t> use(data.observations.size(), 0);
  for (size_t k = 0; k < use.size(); ++k) use[k] = poses[data.observations[k].sample].set;

  // The robust solve, the outliers flagged per camera, the least-squares solve on the inliers.
  int iterations = 0;
  double solve_seconds = 0;
  if (options.loss != Loss::kNone) {
    Problem robust = Build(data, &cams, &poses, use, options.loss, options.loss_scale_px);
    const ceres::Solver::Summary rs = Solve(robust.problem.get(), options);
    iterations += static_cast<int>(rs.iterations.size());
    solve_seconds += rs.total_time_in_seconds;
    ++out.stages;
    std::vector<std::vector<double>> norms(nc);
    for (size_t k = 0; k < use.size(); ++k) {
      if (use[k]) {
        const CalibrationObservation& o = data.observations[k];
        norms[o.camera].push_back(ResidualOf(data, cams, poses, o).norm());
      }
    }
    std::vector<double> threshold(nc, options.outlier_min_px);
    for (int i = 0; i < nc; ++i) {
      std::vector<double>& n = norms[i];
      if (n.empty()) continue;
      std::nth_element(n.begin(), n.begin() + n.size() / 2, n.end());
      const double sigma = n[n.size() / 2] / kRayleighMedian;
      out.cameras[i].sigma_px = sigma;
      threshold[i] = std::max(options.outlier_min_px, options.outlier_sigmas * sigma);
    }
    for (size_t k = 0; k < use.size(); ++k) {
      if (!use[k]) continue;
      const CalibrationObservation& o = data.observations[k];
      if (ResidualOf(data, cams, poses, o).norm() > threshold[o.camera]) use[k] = 0;
    }
  }
  Problem final_problem = Build(data, &cams, &poses, use, Loss::kNone, 1.0);
  const ceres::Solver::Summary fs = Solve(final_problem.problem.get(), options);
  iterations += static_cast<int>(fs.iterations.size());
  solve_seconds += fs.total_time_in_seconds;
  ++out.stages;
  out.iterations = iterations;
  out.solve_seconds = solve_seconds;
  out.termination = ceres::TerminationTypeToString(fs.termination_type);
  out.converged = fs.termination_type == ceres::CONVERGENCE;

  // Residuals and per-camera statistics.
  out.inlier = use;
  out.residual_px.assign(data.observations.size(), NAN);
  std::vector<double> sum2(nc, 0.0);
  double total2 = 0;
  for (size_t k = 0; k < use.size(); ++k) {
    const CalibrationObservation& o = data.observations[k];
    if (!poses[o.sample].set) continue;
    const double r = ResidualOf(data, cams, poses, o).norm();
    out.residual_px[k] = r;
    if (use[k]) {
      ++out.cameras[o.camera].used;
      sum2[o.camera] += r * r;
      total2 += r * r;
    } else {
      ++out.cameras[o.camera].rejected;
    }
  }
  int n_par = 0;
  for (int i = 0; i < nc; ++i) {
    CameraStats& st = out.cameras[i];
    st.name = cams[i].name;
    st.initialisation = cams[i].initialisation;
    st.rms_px = st.used ? std::sqrt(sum2[i] / st.used) : NAN;
    n_par += cams[i].FreeCount() - (i == 0 ? 6 : 0);
  }
  int n_poses = 0;
  for (const BoardPose& bp : poses) n_poses += bp.set;
  n_par += 6 * n_poses;
  const int m = final_problem.residuals;
  out.sigma_px = m > n_par ? std::sqrt(total2 / (m - n_par)) : NAN;

  // The covariance of the cameras' parameters (the board poses marginalised).
  std::vector<const double*> blocks;
  const auto add = [&](const std::string& camera, geometry::ParameterKind kind) {
    out.parameter_names.push_back(camera + "." + geometry::Info(kind).name);
    out.parameter_units.push_back(geometry::Info(kind).unit);
  };
  using K = geometry::ParameterKind;
  for (int i = 0; i < nc; ++i) {
    CamState& cs = cams[i];
    if (i > 0) {
      blocks.push_back(cs.q);
      for (K k : {K::kRotX, K::kRotY, K::kRotZ}) add(cs.name, k);
      blocks.push_back(cs.c);
      for (K k : {K::kCentreX, K::kCentreY, K::kCentreZ}) add(cs.name, k);
    }
    if (cs.free_k) {
      blocks.push_back(cs.k);
      for (K k : {K::kFx, K::kFy, K::kU0, K::kV0}) add(cs.name, k);
    }
    if (cs.free_d) {
      blocks.push_back(cs.d);
      const char* names[5] = {"k1", "k2", "p1", "p2", "k3"};
      for (int j = 0; j < 5; ++j) {
        if (!cs.free_dist[j]) continue;
        out.parameter_names.push_back(cs.name + "." + names[j]);
        out.parameter_units.push_back("1");
      }
    }
  }
  const int n_cov = static_cast<int>(out.parameter_names.size());
  if (options.covariance && n_cov > 0 && m > n_par) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.num_threads = options.threads;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (size_t a = 0; a < blocks.size(); ++a)
      for (size_t b = a; b < blocks.size(); ++b) pairs.emplace_back(blocks[a], blocks[b]);
    std::vector<double> buf(static_cast<size_t>(n_cov) * n_cov);
    if (cov.Compute(pairs, final_problem.problem.get()) &&
        cov.GetCovarianceMatrixInTangentSpace(blocks, buf.data())) {
      out.covariance = Eigen::Map<Eigen::MatrixXd>(buf.data(), n_cov, n_cov).transpose();
      out.covariance *= out.sigma_px * out.sigma_px;
      out.covariance_ok = out.covariance.allFinite();
    }
  }
  for (int i = 0; i < nc; ++i) out.rig.cameras.push_back(cams[i].ToCamera());
  if (out.covariance_ok) {
    int off = 0;
    for (int i = 0; i < nc; ++i) {
      CameraStats& st = out.cameras[i];
      if (i == 0) {
        st.std_rotation_deg.setZero();
        st.std_centre_mm.setZero();
        st.std_centre_cam_mm.setZero();
      } else {
        const Eigen::Matrix3d Cc = out.covariance.block<3, 3>(off + 3, off + 3);
        st.std_rotation_deg =
            out.covariance.block<3, 3>(off, off).diagonal().cwiseSqrt() * util::kRadToDeg;
        st.std_centre_mm = Cc.diagonal().cwiseSqrt() * 1e3;
        const Eigen::Matrix3d& R = out.rig.cameras[i].R;
        st.std_centre_cam_mm = (R * Cc * R.transpose()).diagonal().cwiseSqrt() * 1e3;
        off += 6;
      }
      if (cams[i].free_k) {
        const char* names[4] = {"fx", "fy", "u0", "v0"};
        for (int a = 0; a < 4; ++a)
          st.std_intrinsics.emplace_back(names[a], std::sqrt(out.covariance(off + a, off + a)));
        off += 4;
      }
      if (cams[i].free_d) {
        const char* names[5] = {"k1", "k2", "p1", "p2", "k3"};
        for (int a = 0; a < 5; ++a) {
          if (!cams[i].free_dist[a]) continue;
          st.std_intrinsics.emplace_back(names[a], std::sqrt(out.covariance(off, off)));
          ++off;
        }
      }
    }
  } else if (options.covariance) {
    out.covariance.resize(0, 0);
    out.warnings.push_back(
        "the covariance could not be computed (the problem is rank deficient: some parameter "
        "is not determined by these images); no standard deviations are reported");
  }
  result.board_in_W.resize(ni);
  for (int k = 0; k < ni; ++k) {
    if (poses[k].set) result.board_in_W[k] = poses[k].Iso();
  }
  out.total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

std::vector<ObservationResidual> ObservationResiduals(const CalibrationData& data,
                                                      const BoardViewsSummary& summary) {
  std::vector<ObservationResidual> out(data.observations.size());
  for (size_t k = 0; k < out.size(); ++k) {
    const CalibrationObservation& o = data.observations[k];
    const std::optional<Eigen::Isometry3d>& pose = summary.board_in_W[o.sample];
    if (!pose) continue;
    out[k].point_in_W = *pose * data.board_points[o.point];
    const std::optional<Eigen::Vector2d> uv =
        geometry::ProjectPixel(summary.calibration.rig.cameras[o.camera], out[k].point_in_W);
    if (uv) out[k].residual_px = *uv - o.uv;
  }
  return out;
}

}  // namespace vergence::calibration
