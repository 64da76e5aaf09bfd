#include "vergence/calibration/quality.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "vergence/calibration/problem.h"
#include "vergence/calibration/reprojection_error.h"
#include "vergence/util/error.h"
#include "vergence/util/format.h"
#include "vergence/util/progress.h"
#include "vergence/util/statistics.h"
#include "vergence/util/units.h"

namespace vergence::calibration {
namespace {

using internal::kRayleighMedian;
constexpr int kMinCameraObservations = 6;  // as CalibrateOptions::min_observations
constexpr int kMinPointObservations = 3;

// The part of a parameter name after the camera's (or tool point's) name: "rx", "cz", "fx", ...
std::string Suffix(const std::string& name) { return name.substr(name.rfind('.') + 1); }
std::string Owner(const std::string& name) { return name.substr(0, name.rfind('.')); }
// "tool.x" or "tool3.z": a tracked point's offset in the tool frame.
bool IsTool(const std::string& name) {
  const std::string o = Owner(name);
  return o.rfind("tool", 0) == 0 && o.find_first_not_of("0123456789", 4) == std::string::npos;
}

// The user's unit of a parameter in a covariance unit ("rad", "m", "px", "1") and the factor.
struct DisplayUnit {
  const char* unit;
  double per_si;
};
DisplayUnit DisplayOf(const std::string& si_unit) {
  if (si_unit == "rad") return {"deg", util::kRadToDeg};
  if (si_unit == "m") return {"mm", 1e3};
  if (si_unit == "px") return {"px", 1.0};
  if (si_unit == "s") return {"ms", 1e3};
  return {"1", 1.0};
}
// The scaled unit of the observability analysis: SI per unit.
DisplayUnit ScaledOf(const std::string& si_unit) {
  if (si_unit == "rad") return {"mrad", 1e-3};
  if (si_unit == "m") return {"mm", 1e-3};
  if (si_unit == "px") return {"px", 1.0};
  if (si_unit == "s") return {"ms", 1e-3};
  return {"1e-3", 1e-3};
}

// Warm-started plain least-squares refits of the full solve's inliers, reweighted. The cost
// functions of the inliers (the solve's own: reprojection_error.h) are built once; each refit
// is a dense Gauss-Newton on the tangent spaces of the free blocks (the rotation manifold, the
// free distortion terms), from the full solution, so a resample costs a few evaluations of the
// residuals and no problem construction. Near the minimum Gauss-Newton converges as fast as
// Ceres' Levenberg-Marquardt; a step that raises the cost ends the refit at the previous point.
class Refitter {
 public:
  Refitter(const CalibrationData& data, const CalibrateSummary& summary, int max_iterations)
      : data_(data),
        summary_(summary),
        base_(internal::StateOfSummary(summary)),
        work_(base_),
        max_iterations_(max_iterations) {
    for (const CalibrationObservation& o : data.observations) {
      num_cameras_ = std::max(num_cameras_, o.camera + 1);
      num_points_ = std::max(num_points_, o.point + 1);
    }
    num_cameras_ = std::max(num_cameras_, static_cast<int>(base_.cams.size()));
    // The free blocks in covariance order, with their tangent offsets.
    int offset = 0;
    for (double* b : internal::FreeBlocks(&work_, data.has_orientations)) {
      Block blk;
      blk.x = b;
      for (internal::CamState& cs : work_.cams) {
        if (b == cs.q) {
          blk.ambient = 4;
          blk.tangent = 3;
          blk.manifold = &rotation_;
        } else if (b == cs.c) {
          blk.ambient = blk.tangent = 3;
        } else if (b == cs.k) {
          blk.ambient = blk.tangent = 4;
        } else if (b == cs.d) {
          blk.ambient = 5;
          std::vector<int> fixed;
          for (int j = 0; j < 5; ++j) {
            if (!cs.free_dist[j]) fixed.push_back(j);
          }
          blk.tangent = 5 - static_cast<int>(fixed.size());
          if (!fixed.empty()) {
            subsets_.push_back(std::make_unique<ceres::SubsetManifold>(5, fixed));
            blk.manifold = subsets_.back().get();
          }
        }
      }
      if (b == work_.board_q) {
        blk.ambient = 4;
        blk.tangent = 3;
        blk.manifold = &rotation_;
      }
      if (b == work_.time_offset) blk.ambient = blk.tangent = 1;
      if (blk.ambient == 0) blk.ambient = blk.tangent = 3;  // a tool point, the board's origin
      blk.offset = offset;
      offset += blk.tangent;
      blocks_.push_back(blk);
    }
    n_ = offset;
    // One cost function per inlier, its parameter blocks as in internal::BuildProblem.
    for (size_t k = 0; k < data.observations.size(); ++k) {
      if (!summary.inlier[k]) continue;
      Term t;
      t.observation = static_cast<int>(k);
      internal::ObservationCost oc =
          internal::MakeObservationCost(data, &work_, data.observations[k]);
      t.cost.reset(oc.cost);
      t.params = oc.blocks;
      for (double* p : t.params) t.block.push_back(BlockOf(p));
      terms_.push_back(std::move(t));
    }
  }

  // Refits with `weight` per observation (0: left out; only the full solve's inliers count).
  // False when a camera keeps fewer than 6 observations or a tracked point fewer than 3 (the
  // refit would be undetermined) or the normal equations are singular.
  bool Fit(const std::vector<double>& weight, internal::State* s) {
    std::vector<int> per_camera(num_cameras_, 0), per_point(num_points_, 0);
    for (const Term& t : terms_) {
      if (!(weight[t.observation] > 0)) continue;
      ++per_camera[data_.observations[t.observation].camera];
      ++per_point[data_.observations[t.observation].point];
    }
    for (int n : per_camera) {
      if (n < kMinCameraObservations) return false;
    }
    if (data_.has_orientations && !base_.board) {
      for (int n : per_point) {
        if (n < kMinPointObservations) return false;
      }
    }
    Restore(base_);
    double cost = Accumulate(weight, true);
    bool ok = std::isfinite(cost);
    for (int it = 0; ok && it < max_iterations_; ++it) {
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(H_);
      if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) {
        ok = false;
        break;
      }
      const Eigen::VectorXd step = -ldlt.solve(g_);
      const internal::State before = work_;
      Apply(step);
      const double new_cost = Accumulate(weight, true);
      if (!(new_cost <= cost * (1 + 1e-12) + 1e-30)) {  // no progress: keep the previous point
        Restore(before);
        break;
      }
      const bool converged =
          cost - new_cost <= 1e-12 * cost || step.lpNorm<Eigen::Infinity>() < 1e-12;
      cost = new_cost;
      if (converged) break;
    }
    work_.SyncBoard();
    *s = work_;
    return ok;
  }

  // The tangent-space deviation of `s` from the full solution, in covariance order (SI).
  Eigen::VectorXd Deviation(const internal::State& s) const {
    Eigen::VectorXd d(summary_.parameter_names.size());
    int off = 0;
    for (size_t i = 0; i < s.cams.size(); ++i) {
      const internal::CamState& a = s.cams[i];
      const internal::CamState& b = base_.cams[i];
      const Eigen::Quaterniond qa(a.q[0], a.q[1], a.q[2], a.q[3]),
          qb(b.q[0], b.q[1], b.q[2], b.q[3]);
      const Eigen::AngleAxisd aa(qa.normalized() * qb.normalized().conjugate());
      d.segment<3>(off) = aa.angle() * aa.axis();
      for (int j = 0; j < 3; ++j) d[off + 3 + j] = a.c[j] - b.c[j];
      off += 6;
      if (a.free_k) {
        for (int j = 0; j < 4; ++j) d[off + j] = a.k[j] - b.k[j];
        off += 4;
      }
      if (a.free_d) {
        for (int j = 0; j < 5; ++j) {
          if (a.free_dist[j]) d[off++] = a.d[j] - b.d[j];
        }
      }
    }
    if (s.board) {
      const Eigen::Quaterniond qa(s.board_q[0], s.board_q[1], s.board_q[2], s.board_q[3]),
          qb(base_.board_q[0], base_.board_q[1], base_.board_q[2], base_.board_q[3]);
      const Eigen::AngleAxisd aa(qa.normalized() * qb.normalized().conjugate());
      d.segment<3>(off) = aa.angle() * aa.axis();
      for (int j = 0; j < 3; ++j) d[off + 3 + j] = s.board_t[j] - base_.board_t[j];
      off += 6;
    } else if (data_.has_orientations) {
      for (size_t p = 0; p < s.tools.size(); ++p) {
        for (int j = 0; j < 3; ++j) d[off + j] = s.tools[p][j] - base_.tools[p][j];
        off += 3;
      }
    }
    if (s.time_offset_free) d[off++] = s.time_offset[0] - base_.time_offset[0];
    VERGENCE_CHECK(off == d.size(), "quality: the deviation does not match the covariance");
    return d;
  }

 private:
  struct Block {
    double* x = nullptr;
    int ambient = 0, tangent = 0, offset = -1;  // offset -1: constant
    const ceres::Manifold* manifold = nullptr;  // nullptr: Euclidean
  };
  struct Term {
    std::unique_ptr<ceres::CostFunction> cost;
    std::vector<double*> params;
    std::vector<int> block;  // index into blocks_ or -1 (constant)
    int observation = 0;
  };

  int BlockOf(const double* p) const {
    for (size_t b = 0; b < blocks_.size(); ++b) {
      if (blocks_[b].x == p) return static_cast<int>(b);
    }
    return -1;
  }

  // Copies the values of `s` into the work state (whose addresses the terms hold).
  void Restore(const internal::State& s) {
    for (size_t i = 0; i < s.cams.size(); ++i) work_.cams[i] = s.cams[i];
    for (size_t p = 0; p < s.tools.size(); ++p) work_.tools[p] = s.tools[p];
    std::copy(s.board_q, s.board_q + 4, work_.board_q);
    std::copy(s.board_t, s.board_t + 3, work_.board_t);
    work_.time_offset[0] = s.time_offset[0];
  }

  void Apply(const Eigen::VectorXd& step) {
    for (const Block& b : blocks_) {
      if (b.manifold) {
        double out[5];
        b.manifold->Plus(b.x, step.data() + b.offset, out);
        std::copy(out, out + b.ambient, b.x);
      } else {
        for (int j = 0; j < b.ambient; ++j) b.x[j] += step[b.offset + j];
      }
    }
  }

  // The weighted cost at the work state; with `normal`, also H_ = Σ w JᵀJ and g_ = Σ w Jᵀr
  // over the tangent spaces.
  double Accumulate(const std::vector<double>& weight, bool normal) {
    std::vector<Eigen::MatrixXd> plus(blocks_.size());
    for (size_t b = 0; b < blocks_.size(); ++b) {
      const Block& blk = blocks_[b];
      if (!blk.manifold) continue;
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(blk.ambient,
                                                                               blk.tangent);
      blk.manifold->PlusJacobian(blk.x, m.data());
      plus[b] = m;
    }
    if (normal) {
      H_.setZero(n_, n_);
      g_.setZero(n_);
    }
    double cost = 0;
    double r[2];
    double jac_storage[6][2 * 5];
    double* jac[6];
    // At most 21 tangent columns a term: q 3, c 3, k 4, d 5, then a tool point 3 or the
    // board's pose 3 + 3 (no heap in the loop).
    constexpr int kMaxCols = 21;
    Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::ColMajor, 2, kMaxCols> J(2, kMaxCols);
    std::vector<int> cols;
    for (const Term& t : terms_) {
      const double w = weight[t.observation];
      if (!(w > 0)) continue;
      for (size_t p = 0; p < t.params.size(); ++p)
        jac[p] = t.block[p] >= 0 ? jac_storage[p] : nullptr;
      if (!t.cost->Evaluate(t.params.data(), r, normal ? jac : nullptr)) return NAN;
      cost += w * (r[0] * r[0] + r[1] * r[1]);
      if (!normal) continue;
      // The term's tangent columns, gathered, then scattered into H_.
      cols.clear();
      int m = 0;
      for (size_t p = 0; p < t.params.size(); ++p) {
        if (t.block[p] < 0) continue;
        const Block& blk = blocks_[t.block[p]];
        const Eigen::Map<const Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor>> ja(
            jac[p], 2, blk.ambient);
        if (blk.manifold) {
          J.middleCols(m, blk.tangent) = ja * plus[t.block[p]];
        } else {
          J.middleCols(m, blk.tangent) = ja;
        }
        for (int j = 0; j < blk.tangent; ++j) cols.push_back(blk.offset + j);
        m += blk.tangent;
      }
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxCols, kMaxCols> JtJ =
          w * J.leftCols(m).transpose() * J.leftCols(m);
      const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxCols, 1> Jtr =
          w * J.leftCols(m).transpose() * Eigen::Vector2d(r[0], r[1]);
      for (int a = 0; a < m; ++a) {
        g_[cols[a]] += Jtr[a];
        for (int b = 0; b < m; ++b) H_(cols[a], cols[b]) += JtJ(a, b);
      }
    }
    return cost;
  }

  const CalibrationData& data_;
  const CalibrateSummary& summary_;
  internal::State base_, work_;
  int max_iterations_;
  int num_cameras_ = 0, num_points_ = 1;
  RotationManifold rotation_;
  std::vector<std::unique_ptr<ceres::SubsetManifold>> subsets_;
  std::vector<Block> blocks_;
  std::vector<Term> terms_;
  int n_ = 0;
  Eigen::MatrixXd H_;
  Eigen::VectorXd g_;
};

// Per sample: the indices of its observations.
std::vector<std::vector<int>> ObservationsOfSamples(const CalibrationData& data) {
  std::vector<std::vector<int>> of(data.positions.size());
  for (size_t k = 0; k < data.observations.size(); ++k) {
    of[data.observations[k].sample].push_back(static_cast<int>(k));
  }
  return of;
}

std::vector<double> InlierWeights(const CalibrateSummary& summary) {
  return std::vector<double>(summary.inlier.begin(), summary.inlier.end());
}

void RequireFromCalibrate(const CalibrationData& data, const CalibrateSummary& summary) {
  Require(summary.inlier.size() == data.observations.size() &&
              summary.rig.cameras.size() == static_cast<size_t>(data.num_cameras),
          "quality: the calibration summary does not belong to this log", data.source);
}

// Words for the camera-centre part of a direction: along the camera's optical axis or across.
bool AlongOpticalAxis(const CalibrateSummary& summary, const std::string& camera,
                      const std::vector<std::string>& names, const Eigen::VectorXd& v) {
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  for (size_t j = 0; j < names.size(); ++j) {
    if (Owner(names[j]) != camera) continue;
    const std::string s = Suffix(names[j]);
    if (s == "cx") w.x() = v[j];
    if (s == "cy") w.y() = v[j];
    if (s == "cz") w.z() = v[j];
  }
  for (const geometry::Camera& cam : summary.rig.cameras) {
    if (cam.name == camera && w.norm() > 0) {
      return std::abs((cam.R * w).z()) > 0.7 * w.norm();
    }
  }
  return false;
}

// The advice for a camera's rotation about a lateral axis traded against its lateral position.
std::string Lateral(const std::string& camera) {
  return "move the robot over a wider part of the image of camera '" + camera +
         "' and over a larger depth range (separates its position from its rotation)";
}

// The motions that would determine a direction dominated by `components`.
std::string AdviceFor(const CalibrateSummary& summary, const std::vector<std::string>& names,
                      const Eigen::VectorXd& v,
                      const std::vector<std::pair<std::string, double>>& components) {
  std::vector<std::string> advice;
  auto add = [&](const std::string& a) {
    if (std::find(advice.begin(), advice.end(), a) == advice.end()) advice.push_back(a);
  };
  // A tool offset in the direction (at least 0.2 of it) trades against a common shift of the
  // cameras: only tilting the tool separates them.
  int tool_axis = -1;
  double tool_norm2 = 0, tool_max = 0;
  for (size_t j = 0; j < names.size(); ++j) {
    if (!IsTool(names[j])) continue;
    tool_norm2 += v[j] * v[j];
    if (std::abs(v[j]) > tool_max) {
      tool_max = std::abs(v[j]);
      tool_axis = Suffix(names[j])[0] - 'x';
    }
  }
  if (tool_axis >= 0 && tool_norm2 >= 0.04) {
    const char* others = tool_axis == 0 ? "y or z" : tool_axis == 1 ? "x or z" : "x or y";
    // The cameras' part is the common shift the offset trades against: no other advice.
    return "add poses that tilt the tool about its " + std::string(others) + " axis by 20° or more";
  }
  for (size_t c = 0; c < components.size() && c < 2; ++c) {
    const std::string& name = components[c].first;
    const std::string s = Suffix(name), owner = Owner(name);
    if (IsTool(name)) {
      continue;  // above
    } else if (name == "time_offset") {
      add("record while the robot moves faster, with changes of speed and direction (the "
          "clock offset shows only in motion)");
    } else if (s == "cx" || s == "cy" || s == "cz") {
      if (AlongOpticalAxis(summary, owner, names, v)) {
        add("move the robot toward and away from camera '" + owner +
            "' (a larger depth range along its optical axis)");
      } else {
        add(Lateral(owner));
      }
    } else if (s == "rz") {
      add("spread the motions out to the corners of the image of camera '" + owner + "'");
    } else if (s == "rx" || s == "ry") {
      add(Lateral(owner));
    } else if (s == "fx" || s == "fy") {
      add("move the robot toward and away from camera '" + owner +
          "' (focal length and distance separate only over a depth range)");
    } else if (s == "u0" || s == "v0") {
      add("cover the whole image of camera '" + owner + "'");
    } else {
      add("reach the edges and corners of the image of camera '" + owner + "'");
    }
  }
  std::string out;
  for (size_t a = 0; a < advice.size(); ++a) out += (a ? "; " : "") + advice[a];
  return out;
}

// Grade thresholds (docs/method.md, "Calibration quality"): on the weakest σ in the scaled
// units (mm ≈ mrad) and on the condition number of the scaled Jacobian; the worse of the two.
constexpr double kGradeSigma[4] = {0.5, 2.0, 10.0, 1000.0};   // A, B, C, D upper bounds
constexpr double kGradeCondition[4] = {300, 3000, 3e4, 1e7};  // A, B, C, D upper bounds

int GradeIndex(double value, const double (&bounds)[4]) {
  for (int g = 0; g < 4; ++g) {
    if (value <= bounds[g]) return g;
  }
  return 4;
}

}  // namespace

HoldoutSpec ParseHoldout(const std::string& text) {
  HoldoutSpec spec;
  if (text == "auto") return spec;
  if (text == "loo") {
    spec.kind = HoldoutSpec::Kind::kLeaveOneOut;
    return spec;
  }
  if (text == "none") {
    spec.kind = HoldoutSpec::Kind::kNone;
    return spec;
  }
  if (text.rfind("kfold:", 0) == 0) {
    const std::string k = text.substr(6);
    Require(!k.empty() && k.size() <= 6 && k.find_first_not_of("0123456789") == std::string::npos &&
                std::stoi(k) >= 2,
            Param("holdout") + ": 'kfold:K' needs a whole number K >= 2 (got '" + text + "')");
    spec.kind = HoldoutSpec::Kind::kKFold;
    spec.folds = std::stoi(k);
    return spec;
  }
  throw InputError(Param("holdout") + ": expected auto, loo, kfold:K or none (got '" + text + "')");
}

std::string ToString(const HoldoutSpec& spec) {
  switch (spec.kind) {
    case HoldoutSpec::Kind::kAuto:
      return "auto";
    case HoldoutSpec::Kind::kLeaveOneOut:
      return "loo";
    case HoldoutSpec::Kind::kKFold:
      return "kfold:" + std::to_string(spec.folds);
    case HoldoutSpec::Kind::kNone:
      return "none";
  }
  return "?";
}

void QualityOptions::Check() const {
  Require(holdout.kind != HoldoutSpec::Kind::kKFold || holdout.folds >= 2,
          Param("holdout") + ": kfold needs at least 2 folds");
  Require(loo_max_poses >= 1 && auto_folds >= 2 && holdout_max_poses >= loo_max_poses,
          "quality: loo_max_poses >= 1, auto_folds >= 2, holdout_max_poses >= loo_max_poses");
  Require(std::isfinite(flag_factor) && flag_factor > 0, "quality: flag_factor must be > 0");
  Require(bootstrap >= 0 && bootstrap <= 100000,
          Param("bootstrap") + ": resamples must be in 0..100000");
  Require(std::isfinite(spread_ratio_flag) && spread_ratio_flag > 0,
          "quality: spread_ratio_flag must be > 0");
  Require(max_iterations >= 1, "quality: max_iterations must be >= 1");
  Require(weakest_directions >= 1, "quality: weakest_directions must be >= 1");
}

ObservabilityResult AnalyseObservability(const CalibrationData& data,
                                         const CalibrateSummary& summary, int weakest_directions) {
  RequireFromCalibrate(data, summary);
  ObservabilityResult out;
  const int n = static_cast<int>(summary.parameter_names.size());
  if (n == 0 || !(summary.sigma_px > 0)) return out;
  // JᵀJ scaled: column j in its scaled unit (SI per unit: D_j).
  Eigen::VectorXd D(n);
  for (int j = 0; j < n; ++j) {
    const DisplayUnit u = ScaledOf(summary.parameter_units[j]);
    D[j] = u.per_si;
    out.names.push_back(summary.parameter_names[j]);
    out.units.push_back(u.unit);
  }
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  if (summary.information.rows() == n) {
    // The streaming solve's Σ JᵀJ over the inliers (no Ceres problem for a large log).
    A = D.asDiagonal() * summary.information * D.asDiagonal();
  } else {
    internal::State s = internal::StateOfSummary(summary);
    std::unique_ptr<ceres::Problem> problem =
        internal::BuildProblem(data, &s, InlierWeights(summary), Loss::kNone, 1.0);
    const std::optional<ceres::CRSMatrix> jacobian =
        internal::FreeBlockJacobian(problem.get(), &s, data.has_orientations, false);
    if (!jacobian || jacobian->num_cols != n) return ObservabilityResult();
    const ceres::CRSMatrix& crs = *jacobian;
    Eigen::VectorXd row(n);
    for (int r = 0; r < crs.num_rows; ++r) {
      row.setZero();
      for (int idx = crs.rows[r]; idx < crs.rows[r + 1]; ++idx)
        row[crs.cols[idx]] = crs.values[idx];
      row = row.cwiseProduct(D);
      A.selfadjointView<Eigen::Lower>().rankUpdate(row);
    }
    A = A.selfadjointView<Eigen::Lower>();
  }
  A /= summary.sigma_px * summary.sigma_px;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
  out.eigenvalues = es.eigenvalues();
  const double lmax = out.eigenvalues[n - 1], lmin = out.eigenvalues[0];
  out.rank_deficient = !(lmin > 1e-12 * lmax);
  out.condition_number = out.rank_deficient ? INFINITY : std::sqrt(lmax / lmin);
  out.weakest_sigma = out.rank_deficient ? INFINITY : 1.0 / std::sqrt(lmin);
  for (int e = 0; e < std::min(n, weakest_directions); ++e) {
    const Eigen::VectorXd v = es.eigenvectors().col(e);
    WeakDirection w;
    w.sigma = out.eigenvalues[e] > 0 ? 1.0 / std::sqrt(out.eigenvalues[e]) : INFINITY;
    std::vector<int> order(n);
    for (int j = 0; j < n; ++j) order[j] = j;
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return std::abs(v[a]) > std::abs(v[b]); });
    // Signs relative to the largest component.
    const double sign = v[order[0]] < 0 ? -1.0 : 1.0;
    for (int j : order) {
      if (w.components.size() == 4 || (!w.components.empty() && std::abs(v[j]) < 0.25)) break;
      w.components.emplace_back(out.names[j], sign * v[j]);
    }
    w.unit = out.units[order[0]];
    const std::string sig = std::isfinite(w.sigma) ? util::Format("%.3g", w.sigma) + " " + w.unit
                                                   : std::string("unbounded");
    if (w.components.size() == 1) {
      w.description = w.components[0].first + " alone, σ " + sig;
    } else if (w.components.size() == 2) {
      w.description = w.components[0].first + " and " + w.components[1].first +
                      (w.components[1].second > 0 ? " move together" : " move against each other") +
                      ", σ " + sig;
    } else {
      for (size_t c = 0; c < w.components.size(); ++c) {
        w.description += (c ? ", " : "") + w.components[c].first + " (" +
                         util::Format("%+.2f", w.components[c].second) + ")";
      }
      w.description += " change together in these proportions, σ " + sig;
    }
    w.advice = AdviceFor(summary, out.names, sign * v, w.components);
    out.weakest.push_back(w);
  }
  const int g = out.rank_deficient ? 4
                                   : std::max(GradeIndex(out.weakest_sigma, kGradeSigma),
                                              GradeIndex(out.condition_number, kGradeCondition));
  out.grade = std::string(1, "ABCDF"[g]);
  out.grade_reason =
      out.rank_deficient
          ? "rank deficient: " + out.weakest[0].description + " is not determined by these motions"
          : "weakest direction σ " + util::Format("%.3g", out.weakest_sigma) + " " +
                out.weakest[0].unit + ", condition number " +
                util::Format("%.3g", out.condition_number);
  out.valid = true;
  return out;
}

HeldOutResult HeldOutErrors(const CalibrationData& data, const CalibrateSummary& summary,
                            const QualityOptions& options) {
  options.Check();
  RequireFromCalibrate(data, summary);
  Refitter refitter(data, summary, options.max_iterations);
  const std::vector<std::vector<int>> obs_of_sample = ObservationsOfSamples(data);
  std::vector<int> poses;  // samples with an observation
  for (size_t s = 0; s < obs_of_sample.size(); ++s) {
    if (!obs_of_sample[s].empty()) poses.push_back(static_cast<int>(s));
  }
  const int np = static_cast<int>(poses.size());
  HeldOutResult out;
  int folds = np;
  switch (options.holdout.kind) {
    case HoldoutSpec::Kind::kNone:
      out.method = "none";
      return out;
    case HoldoutSpec::Kind::kLeaveOneOut:
      out.method = "leave-one-out";
      break;
    case HoldoutSpec::Kind::kKFold:
      out.method = "k-fold";
      folds = std::min(np, options.holdout.folds);
      break;
    case HoldoutSpec::Kind::kAuto:
      out.method = np <= options.loo_max_poses ? "leave-one-out" : "k-fold";
      if (np > options.loo_max_poses) folds = options.auto_folds;
      break;
  }
  out.folds = folds;
  const int nc = data.num_cameras;
  Progress progress("held-out", folds, options.progress);
  std::vector<double> ss(data.observations.size(), NAN);  // squared held-out residual
  const std::vector<double> inlier = InlierWeights(summary);
  internal::State refit;
  for (int f = 0; f < folds; ++f) {
    std::vector<double> w = inlier;
    std::vector<int> held;
    for (int j = f; j < np; j += folds) {
      for (int k : obs_of_sample[poses[j]]) {
        w[k] = 0;
        held.push_back(k);
      }
    }
    if (refitter.Fit(w, &refit)) {
      for (int k : held)
        ss[k] = internal::Residual(data, refit, data.observations[k]).squaredNorm();
    } else {
      ++out.failed;
    }
    progress.Add();
  }
  progress.Finish();
  // Per camera and sample: the RMS over the sample's observations in that camera.
  out.pose_error_px.assign(nc, std::vector<double>(data.positions.size(), NAN));
  std::vector<std::vector<uint8_t>> any_inlier(nc, std::vector<uint8_t>(data.positions.size(), 0));
  {
    std::vector<std::vector<double>> sum(nc, std::vector<double>(data.positions.size(), 0.0));
    std::vector<std::vector<int>> count(nc, std::vector<int>(data.positions.size(), 0));
    for (size_t k = 0; k < data.observations.size(); ++k) {
      if (!std::isfinite(ss[k])) continue;
      const CalibrationObservation& o = data.observations[k];
      sum[o.camera][o.sample] += ss[k];
      ++count[o.camera][o.sample];
      any_inlier[o.camera][o.sample] |= summary.inlier[k];
    }
    for (int i = 0; i < nc; ++i) {
      for (size_t s = 0; s < data.positions.size(); ++s) {
        if (count[i][s]) out.pose_error_px[i][s] = std::sqrt(sum[i][s] / count[i][s]);
      }
    }
  }
  for (int i = 0; i < nc; ++i) {
    HeldOutCamera cam;
    cam.name = summary.cameras[i].name;
    cam.training_rms_px = summary.cameras[i].rms_px;
    double sum = 0;
    int n = 0;
    for (size_t k = 0; k < data.observations.size(); ++k) {
      if (data.observations[k].camera != i || !summary.inlier[k] || !std::isfinite(ss[k])) continue;
      sum += ss[k];
      ++n;
    }
    cam.held_out_rms_px = n ? std::sqrt(sum / n) : NAN;
    std::vector<double> e;
    for (size_t s = 0; s < data.positions.size(); ++s) {
      if (any_inlier[i][s] && std::isfinite(out.pose_error_px[i][s])) {
        e.push_back(out.pose_error_px[i][s]);
      }
    }
    cam.poses = static_cast<int>(e.size());
    cam.robust_rms_px = e.empty() ? NAN : std::sqrt(2.0) * util::UpperMedian(e) / kRayleighMedian;
    const double thr = options.flag_factor * cam.robust_rms_px;
    cam.threshold_px = thr;
    for (size_t s = 0; s < data.positions.size(); ++s) {
      const double err = out.pose_error_px[i][s];
      if (!(err > thr)) continue;
      FlaggedPose fp;
      fp.pose = static_cast<int>(s) + 1;
      fp.camera = i;
      fp.error_px = err;
      fp.threshold_px = thr;
      fp.rejected = !any_inlier[i][s];
      fp.message = "pose " + std::to_string(fp.pose) + " disagrees with the others in " + cam.name +
                   " by " + util::Format("%.2f", err) + " px (held out; " +
                   util::Format("%g", options.flag_factor) + " × the held-out RMS is " +
                   util::Format("%.2f", thr) + " px): a bad detection or a wrong robot pose" +
                   (fp.rejected ? " (already rejected as an outlier)" : "");
      out.flagged.push_back(fp);
    }
    out.cameras.push_back(cam);
  }
  std::sort(out.flagged.begin(), out.flagged.end(),
            [](const FlaggedPose& a, const FlaggedPose& b) { return a.error_px > b.error_px; });
  return out;
}

BootstrapResult BootstrapSpread(const CalibrationData& data, const CalibrateSummary& summary,
                                const QualityOptions& options) {
  options.Check();
  RequireFromCalibrate(data, summary);
  BootstrapResult out;
  out.seed = options.bootstrap_seed;
  const int n = static_cast<int>(summary.parameter_names.size());
  if (options.bootstrap == 0 || n == 0) return out;
  Refitter refitter(data, summary, options.max_iterations);
  const std::vector<std::vector<int>> obs_of_sample = ObservationsOfSamples(data);
  std::vector<int> poses;  // samples with an inlier observation
  for (size_t s = 0; s < obs_of_sample.size(); ++s) {
    bool any = false;
    for (int k : obs_of_sample[s]) any = any || summary.inlier[k];
    if (any) poses.push_back(static_cast<int>(s));
  }
  std::mt19937_64 rng(options.bootstrap_seed);
  std::uniform_int_distribution<size_t> pick(0, poses.size() - 1);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(n), sum2 = Eigen::VectorXd::Zero(n);
  Progress progress("bootstrap", options.bootstrap, options.progress);
  internal::State refit;
  std::vector<double> count(data.positions.size());
  std::vector<double> w(data.observations.size());
  for (int b = 0; b < options.bootstrap; ++b) {
    std::fill(count.begin(), count.end(), 0.0);
    for (size_t j = 0; j < poses.size(); ++j) count[poses[pick(rng)]] += 1;
    for (size_t k = 0; k < w.size(); ++k) {
      w[k] = summary.inlier[k] ? count[data.observations[k].sample] : 0.0;
    }
    if (refitter.Fit(w, &refit)) {
      const Eigen::VectorXd d = refitter.Deviation(refit);
      sum += d;
      sum2 += d.cwiseProduct(d);
      ++out.resamples;
    } else {
      ++out.failed;
    }
    progress.Add();
  }
  progress.Finish();
  if (out.resamples < 2) return out;
  const double m = out.resamples;
  std::vector<double> ratios;
  for (int j = 0; j < n; ++j) {
    SpreadParameter p;
    p.name = summary.parameter_names[j];
    const DisplayUnit u = DisplayOf(summary.parameter_units[j]);
    p.unit = u.unit;
    const double var = std::max(0.0, (sum2[j] - sum[j] * sum[j] / m) / (m - 1));
    p.spread = std::sqrt(var) * u.per_si;
    if (summary.covariance_ok) {
      p.sigma = std::sqrt(summary.covariance(j, j)) * u.per_si;
      p.ratio = p.spread / p.sigma;
      p.flagged = p.ratio > options.spread_ratio_flag;
      ratios.push_back(p.ratio);
    }
    out.parameters.push_back(p);
  }
  if (!ratios.empty()) {
    double s = 0;
    for (double r : ratios) s += r;
    out.mean_ratio = s / ratios.size();
    out.median_ratio = util::Median(ratios);
  }
  return out;
}

CalibrationQuality AnalyseQuality(const CalibrationData& data, const CalibrateSummary& summary,
                                  const QualityOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  options.Check();
  CalibrationQuality q;
  q.observability = AnalyseObservability(data, summary, options.weakest_directions);
  q.time_offset = summary.time_offset;
  q.max_time_offset_s = summary.max_time_offset_s;
  int poses = 0;
  for (const auto& obs : ObservationsOfSamples(data)) poses += !obs.empty();
  QualityOptions o = options;
  const int64_t observations = static_cast<int64_t>(data.observations.size());
  if (o.holdout.kind == HoldoutSpec::Kind::kAuto && poses > o.holdout_max_poses) {
    o.holdout.kind = HoldoutSpec::Kind::kNone;
    q.held_out_skipped = "not run by default above " + std::to_string(o.holdout_max_poses) +
                         " poses (this log has " + std::to_string(poses) +
                         "); ask for it with an explicit holdout (kfold:K)";
  } else if (o.holdout.kind == HoldoutSpec::Kind::kAuto &&
             observations > o.holdout_max_observations) {
    o.holdout.kind = HoldoutSpec::Kind::kNone;
    q.held_out_skipped = "not run by default above " + std::to_string(o.holdout_max_observations) +
                         " observations (this log has " + std::to_string(observations) +
                         "); ask for it with an explicit holdout (kfold:K)";
  }
  if (o.holdout.kind == HoldoutSpec::Kind::kNone) {
    if (q.held_out_skipped.empty()) q.held_out_skipped = "not asked for";
  } else {
    q.held_out = HeldOutErrors(data, summary, o);
  }
  if (o.bootstrap > 0 && !o.bootstrap_forced && poses > o.bootstrap_max_poses) {
    q.bootstrap_skipped = "not run by default above " + std::to_string(o.bootstrap_max_poses) +
                          " poses (this log has " + std::to_string(poses) +
                          "); ask for it with an explicit number of resamples";
    o.bootstrap = 0;
  } else if (o.bootstrap > 0 && !o.bootstrap_forced &&
             observations > o.bootstrap_max_observations) {
    q.bootstrap_skipped = "not run by default above " +
                          std::to_string(o.bootstrap_max_observations) +
                          " observations (this log has " + std::to_string(observations) +
                          "); ask for it with an explicit number of resamples";
    o.bootstrap = 0;
  } else if (o.bootstrap == 0) {
    q.bootstrap_skipped = "not asked for";
  }
  if (o.bootstrap > 0) {
    q.bootstrap = BootstrapSpread(data, summary, o);
    if (!summary.covariance_ok) q.bootstrap_skipped = "no covariance σ to compare with";
  }
  // The warnings, in words.
  if (q.held_out) {
    // Poses the full solve kept (its rejected outliers are counted in the statistics already).
    constexpr int kMaxNamed = 10;
    int named = 0;
    for (const FlaggedPose& fp : q.held_out->flagged) {
      if (fp.rejected) continue;
      if (++named <= kMaxNamed) q.warnings.push_back(fp.message);
    }
    if (named > kMaxNamed) {
      q.warnings.push_back(std::to_string(named - kMaxNamed) +
                           " more poses disagree with the others (the report lists them)");
    }
    for (const HeldOutCamera& c : q.held_out->cameras) {
      if (c.held_out_rms_px > 1.5 * c.training_rms_px) {
        q.warnings.push_back("camera '" + c.name + "': the held-out RMS " +
                             util::Format("%.3f", c.held_out_rms_px) + " px is " +
                             util::Format("%.1f", c.held_out_rms_px / c.training_rms_px) +
                             "× the training RMS " + util::Format("%.3f", c.training_rms_px) +
                             " px: the calibration fits its own poses better than it predicts "
                             "new ones (too few poses for its parameters: log more)");
      }
    }
  }
  if (q.bootstrap && std::isfinite(q.bootstrap->mean_ratio)) {
    std::string flagged;
    int nf = 0;
    for (const SpreadParameter& p : q.bootstrap->parameters) {
      if (!p.flagged) continue;
      if (nf++ < 6) {
        flagged +=
            (flagged.empty() ? "" : ", ") + p.name + " " + util::Format("%.2g", p.ratio) + "×";
      }
    }
    if (nf) {
      q.warnings.push_back(
          "the bootstrap spread exceeds " + util::Format("%g", options.spread_ratio_flag) +
          "× the covariance σ for " + std::to_string(nf) + " parameter" + (nf == 1 ? "" : "s") +
          " (" + flagged + (nf > 6 ? ", ..." : "") +
          "): the poses disagree more than the pixel noise explains, a sign of model error "
          "(unmodelled lens distortion, robot inaccuracy, or a time offset between the robot "
          "and the cameras); the σ understate the real uncertainty");
    }
  }
  const ObservabilityResult& ob = q.observability;
  if (ob.valid && (ob.grade == "C" || ob.grade == "D" || ob.grade == "F")) {
    for (const WeakDirection& w : ob.weakest) {
      if (!(w.sigma > kGradeSigma[1]) && ob.grade != "F") continue;
      q.warnings.push_back("weakly determined (grade " + ob.grade + "): " + w.description + ": " +
                           w.advice);
      if (ob.grade != "F") break;
    }
  }
  q.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return q;
}

nlohmann::json QualityJson(const CalibrationQuality& q) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json j;
  const ObservabilityResult& ob = q.observability;
  nlohmann::json weak = nlohmann::json::array();
  for (const WeakDirection& w : ob.weakest) {
    nlohmann::json comps = nlohmann::json::array();
    for (const auto& [name, c] : w.components)
      comps.push_back({{"parameter", name}, {"weight", c}});
    weak.push_back({{"sigma", num(w.sigma)},
                    {"unit", w.unit},
                    {"components", comps},
                    {"description", w.description},
                    {"advice", w.advice}});
  }
  std::vector<double> eig(ob.eigenvalues.data(), ob.eigenvalues.data() + ob.eigenvalues.size());
  j["observability"] = {{"valid", ob.valid},
                        {"grade", ob.grade},
                        {"grade_reason", ob.grade_reason},
                        {"condition_number", num(ob.condition_number)},
                        {"weakest_sigma", num(ob.weakest_sigma)},
                        {"rank_deficient", ob.rank_deficient},
                        {"parameters", ob.names},
                        {"scaled_units", ob.units},
                        {"eigenvalues", eig},
                        {"weakest", weak}};
  if (q.held_out) {
    const HeldOutResult& h = *q.held_out;
    nlohmann::json cams = nlohmann::json::array();
    for (const HeldOutCamera& c : h.cameras) {
      cams.push_back({{"name", c.name},
                      {"training_rms_px", num(c.training_rms_px)},
                      {"held_out_rms_px", num(c.held_out_rms_px)},
                      {"robust_rms_px", num(c.robust_rms_px)},
                      {"threshold_px", num(c.threshold_px)},
                      {"poses", c.poses}});
    }
    nlohmann::json flagged = nlohmann::json::array();
    for (const FlaggedPose& f : h.flagged) {
      flagged.push_back({{"pose", f.pose},
                         {"camera", h.cameras[f.camera].name},
                         {"error_px", f.error_px},
                         {"threshold_px", f.threshold_px},
                         {"rejected", f.rejected},
                         {"message", f.message}});
    }
    j["held_out"] = {{"method", h.method},
                     {"folds", h.folds},
                     {"failed", h.failed},
                     {"cameras", cams},
                     {"flagged", flagged}};
  } else {
    j["held_out"] = {{"method", "none"}, {"skipped", q.held_out_skipped}};
  }
  if (q.bootstrap) {
    const BootstrapResult& b = *q.bootstrap;
    nlohmann::json params = nlohmann::json::array();
    for (const SpreadParameter& p : b.parameters) {
      params.push_back({{"name", p.name},
                        {"unit", p.unit},
                        {"sigma", num(p.sigma)},
                        {"spread", num(p.spread)},
                        {"ratio", num(p.ratio)},
                        {"flagged", p.flagged}});
    }
    j["bootstrap"] = {{"resamples", b.resamples},
                      {"failed", b.failed},
                      {"seed", b.seed},
                      {"mean_ratio", num(b.mean_ratio)},
                      {"median_ratio", num(b.median_ratio)},
                      {"parameters", params}};
  } else {
    j["bootstrap"] = {{"resamples", 0}, {"skipped", q.bootstrap_skipped}};
  }
  if (q.time_offset.present) j["time_offset"] = TimeOffsetJson(q.time_offset, q.max_time_offset_s);
  j["warnings"] = q.warnings;
  j["seconds"] = q.seconds;
  return j;
}

}  // namespace vergence::calibration
