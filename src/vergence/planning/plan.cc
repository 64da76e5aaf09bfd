#include "vergence/planning/plan.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/information.h"
#include "vergence/calibration/simulate.h"
#include "vergence/geometry/camera.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/error.h"
#include "vergence/util/parallel.h"
#include "vergence/util/statistics.h"
#include "vergence/util/suggest.h"
#include "vergence/util/units.h"

namespace vergence::planning {
namespace {

using namespace calibration;

// Prior information (per scaled unit², i.e. a σ of 1000 mm or 1000 mrad) that keeps the greedy
// start invertible before the poses determine every parameter; left out of the prediction.
constexpr double kRidge = 1e-6;
// SI per scaled unit (mm, mrad) of every parameter here.
constexpr double kScaled = 1e-3;
// The power of MV-optimal's power mean of the centre variances.
constexpr double kMvPower = 64.0;

// The `q` quantile of sqrt(χ²_ν / ν) (Wilson–Hilferty).
double NoiseEstimateQuantile(double q, double nu) {
  if (!(q > 0) || !(nu > 0)) return 1.0;
  const double z = boost::math::quantile(boost::math::normal(), q);
  const double a = 2.0 / (9.0 * nu);
  const double c = 1.0 - a + z * std::sqrt(a);
  return std::sqrt(std::max(0.0, c * c * c));
}

// Per pose, the rows of the scaled, noise-normalised Jacobian of its observations: information
// = Σ rowsᵀ rows.
struct Model {
  int n = 0, cameras = 0;
  std::vector<std::string> names, units;
  std::vector<int> centre_cols;
  std::vector<Eigen::MatrixXd> rows;       // per pose: (2 · cameras seeing it) × n
  std::vector<std::vector<uint8_t>> seen;  // per pose, per camera
  std::vector<uint8_t> usable;             // seen by enough cameras
};

Eigen::Vector3d TrackedPoint(const PlanPose& p, const PlanOptions& o) {
  return o.orientations ? Eigen::Vector3d(p.position + p.orientation * o.tool_offset) : p.position;
}

Model BuildModel(const geometry::Rig& nominal, const std::vector<PlanPose>& poses,
                 const PlanOptions& o) {
  Model m;
  m.cameras = static_cast<int>(nominal.cameras.size());
  Require(m.cameras >= 1, "the nominal rig has no cameras");
  for (const geometry::Camera& cam : nominal.cameras) {
    Require(cam.has_intrinsics && cam.has_extrinsics,
            "the nominal rig needs K, R and c for every camera (camera '" + cam.name + "')");
  }
  const int need_cams = o.min_cameras > 0 ? o.min_cameras : m.cameras;
  Require(need_cams <= m.cameras, Param("min_cameras") + ": " + std::to_string(need_cams) +
                                      " cameras asked for, the rig has " +
                                      std::to_string(m.cameras));
  CalibrationData data;
  data.num_cameras = m.cameras;
  data.has_orientations = o.orientations;
  data.source = "plan";
  m.seen.assign(poses.size(), std::vector<uint8_t>(m.cameras, 0));
  m.usable.assign(poses.size(), 0);
  for (size_t p = 0; p < poses.size(); ++p) {
    data.positions.push_back(poses[p].position);
    data.orientations.push_back(poses[p].orientation);
    const Eigen::Vector3d r = TrackedPoint(poses[p], o);
    int count = 0;
    for (int i = 0; i < m.cameras; ++i) {
      const geometry::Camera& cam = nominal.cameras[i];
      const bool recorded = !poses[p].observed.empty();
      // A recorded pose: the cameras that saw it (with a margin, also inside it at the
      // nominal rig); otherwise the projection with the margin.
      const bool visible =
          recorded ? (i < static_cast<int>(poses[p].observed.size()) && poses[p].observed[i] &&
                      (o.image_margin_px <= 0 || geometry::IsVisible(cam, r, o.image_margin_px)))
                   : geometry::IsVisible(cam, r, o.image_margin_px);
      if (!visible) continue;
      const std::optional<Eigen::Vector2d> uv = geometry::ProjectPixel(cam, r);
      if (!uv) continue;
      m.seen[p][i] = 1;
      ++count;
      CalibrationObservation ob;
      ob.sample = static_cast<int>(p);
      ob.camera = i;
      ob.uv = *uv;  // the Jacobian does not depend on the observed pixel
      data.observations.push_back(ob);
    }
    m.usable[p] = count >= need_cams;
  }
  // Without orientations the logged position is the tracked point (the tool point, held
  // constant, must then be zero).
  const Eigen::Vector3d tool = o.orientations ? o.tool_offset : Eigen::Vector3d::Zero();
  PlanParameters(nominal, o.orientations, &m.names, &m.units);
  for (int i = 0; i < m.cameras; ++i)
    m.centre_cols.insert(m.centre_cols.end(), {6 * i + 3, 6 * i + 4, 6 * i + 5});
  m.n = static_cast<int>(m.names.size());
  m.rows.assign(poses.size(), Eigen::MatrixXd(0, m.n));
  if (data.observations.empty()) return m;
  // The calibration's own residuals and Jacobians, evaluated at the nominal rig; nullopt: a
  // camera that sees no candidate (named by the caller's view counts).
  const std::optional<Eigen::MatrixXd> jacobian = ResidualJacobian(nominal, data, tool);
  if (!jacobian) return m;
  VERGENCE_CHECK(jacobian->cols() == m.n, "plan: the Jacobian does not match the parameters");
  const double w = std::sqrt(1.0 - o.lost_fraction) / o.noise_px * kScaled;
  std::vector<int> filled(poses.size(), 0);
  for (size_t p = 0; p < poses.size(); ++p) {
    int k = 0;
    for (uint8_t v : m.seen[p]) k += v;
    m.rows[p].setZero(2 * k, m.n);
  }
  for (Eigen::Index r = 0; r < jacobian->rows(); ++r) {
    const int p = data.observations[r / 2].sample;
    m.rows[p].row(filled[p]++) = w * jacobian->row(r);
  }
  return m;
}

// Criterion helpers on the scaled information F (with the ridge) and its inverse.
struct Design {
  const Model* model = nullptr;
  // D, A or MV (the task criterion's screen is ScreenGain).
  PlanCriterion criterion = PlanCriterion::kDOptimal;
  Eigen::MatrixXd F, Finv;
  Eigen::MatrixXd weight;       // the task's screen weight, scaled units (empty: none)
  double max_centre_var = 1.0;  // the largest centre variance of Finv (MV's normalisation)

  void Init() {
    F = kRidge * Eigen::MatrixXd::Identity(model->n, model->n);
    Finv = F.inverse();
    UpdateMax();
  }
  void Recompute() {
    Finv = F.ldlt().solve(Eigen::MatrixXd::Identity(model->n, model->n));
    UpdateMax();
  }
  void UpdateMax() {
    max_centre_var = 0;
    for (int j : model->centre_cols) max_centre_var = std::max(max_centre_var, Finv(j, j));
    if (!(max_centre_var > 0)) max_centre_var = 1.0;
  }
  // The scaled covariance after adding pose c (the rank-m update).
  Eigen::MatrixXd CovarianceWith(int c) const {
    const Eigen::MatrixXd& A = model->rows[c];
    if (A.rows() == 0) return Finv;
    const Eigen::MatrixXd B = A * Finv;
    Eigen::MatrixXd S = B * A.transpose();
    S.diagonal().array() += 1.0;
    return Finv - B.transpose() * S.llt().solve(B);
  }
  // The fall of the task's screen tr(W Σ) from adding pose c.
  double ScreenGain(int c) const {
    const Eigen::MatrixXd& A = model->rows[c];
    if (A.rows() == 0) return 0.0;
    const Eigen::MatrixXd B = A * Finv;
    Eigen::MatrixXd S = B * A.transpose();
    S.diagonal().array() += 1.0;
    return S.llt().solve(B * weight * B.transpose()).trace();
  }
  void Add(int c) {
    F.noalias() += model->rows[c].transpose() * model->rows[c];
    Recompute();
  }
  void Remove(int c) {
    F.noalias() -= model->rows[c].transpose() * model->rows[c];
    Recompute();
  }
  // The improvement of the criterion from adding pose c (larger is better): the rise of
  // log det for D, the fall of the centre trace for A.
  double Gain(int c) const { return GainOfRows(model->rows[c]); }
  // The same for a pose of these rows (refinement's trial poses).
  double GainOfRows(const Eigen::MatrixXd& A) const {
    if (A.rows() == 0) return 0.0;
    // Up to four cameras and 32 parameters on the stack (the inner loop of the selection).
    if (A.rows() <= 8 && A.cols() <= 32) return GainOf<8, 32>(A);
    return GainOf<Eigen::Dynamic, Eigen::Dynamic>(A);
  }

 private:
  template <int MaxRows, int MaxCols>
  double GainOf(const Eigen::MatrixXd& A) const {
    using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxRows, MaxCols>;
    using Square = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxRows, MaxRows>;
    const Rows B = A * Finv;  // m × n
    Square S = B * A.transpose();
    S.diagonal().array() += 1.0;
    const Eigen::LLT<Square> llt(S);
    if (criterion == PlanCriterion::kDOptimal) {
      return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
    }
    Rows Bc(B.rows(), model->centre_cols.size());
    for (size_t j = 0; j < model->centre_cols.size(); ++j) Bc.col(j) = B.col(model->centre_cols[j]);
    if (criterion == PlanCriterion::kMvOptimal) {
      // The fall of Σ_j (v_j / v_max)^64, v_j the centre variances before and after.
      const Rows SBc = llt.solve(Bc);
      double gain = 0;
      for (size_t j = 0; j < model->centre_cols.size(); ++j) {
        const int col = model->centre_cols[j];
        const double before = Finv(col, col) / max_centre_var;
        const double after = std::max(0.0, before - Bc.col(j).dot(SBc.col(j)) / max_centre_var);
        gain += std::pow(before, kMvPower) - std::pow(after, kMvPower);
      }
      return gain;
    }
    return (Bc.transpose() * llt.solve(Bc)).trace();
  }
};

// Whether pose c may join a set with `count` views per camera when `left` slots remain after it.
bool Admissible(const Model& m, int c, const std::vector<int>& count, int left, int min_views) {
  if (!m.usable[c]) return false;
  for (int i = 0; i < m.cameras; ++i) {
    if (std::max(0, min_views - count[i] - m.seen[c][i]) > left) return false;
  }
  return true;
}

// The best admissible candidate not in `in_set` (−1: none) and its gain.
std::pair<int, double> BestCandidate(const Design& d, const std::vector<uint8_t>& in_set,
                                     const std::vector<int>& count, int left, int min_views,
                                     int threads) {
  const Model& m = *d.model;
  const int nc = static_cast<int>(m.rows.size());
  std::vector<double> gain(nc, -std::numeric_limits<double>::infinity());
  util::ParallelFor(nc, threads, [&](int64_t b, int64_t e) {
    for (int64_t c = b; c < e; ++c) {
      if (in_set[c] || !Admissible(m, static_cast<int>(c), count, left, min_views)) continue;
      gain[c] = d.Gain(static_cast<int>(c));
    }
  });
  int best = -1;
  for (int c = 0; c < nc; ++c) {
    if (std::isfinite(gain[c]) && (best < 0 || gain[c] > gain[best])) best = c;
  }
  return {best, best >= 0 ? gain[best] : 0.0};
}

PlanPrediction Predict(const Model& m, const std::vector<int>& set) {
  PlanPrediction out;
  out.parameter_names = m.names;
  out.parameter_units = m.units;
  out.views.assign(m.cameras, 0);
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(m.n, m.n);
  for (int c : set) {
    F.noalias() += m.rows[c].transpose() * m.rows[c];
    out.observations += static_cast<int>(m.rows[c].rows() / 2);
    for (int i = 0; i < m.cameras; ++i) out.views[i] += m.seen[c][i];
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(F);
  const Eigen::VectorXd ev = es.eigenvalues();
  if (m.n == 0 || !(ev[0] > 1e-12 * ev[m.n - 1])) return out;
  out.determined = true;
  out.log_det = ev.array().log().sum();
  const Eigen::MatrixXd cov_scaled =
      es.eigenvectors() * ev.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  out.covariance = kScaled * kScaled * cov_scaled;
  out.centre_trace_mm2 = 0;
  out.max_centre_std_m = 0;
  for (int j : m.centre_cols) {
    out.centre_trace_mm2 += cov_scaled(j, j);
    out.max_centre_std_m = std::max(out.max_centre_std_m, std::sqrt(out.covariance(j, j)));
  }
  out.max_rotation_std_rad = 0;
  for (int j : m.centre_cols) {  // the rotation of a camera precedes its centre
    out.max_rotation_std_rad =
        std::max(out.max_rotation_std_rad, std::sqrt(out.covariance(j - 3, j - 3)));
  }
  return out;
}

// The weakest parameter of an undetermined set, for messages.
std::string WeakestOf(const Model& m, const std::vector<int>& set) {
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(m.n, m.n);
  for (int c : set) F.noalias() += m.rows[c].transpose() * m.rows[c];
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(F);
  int j;
  es.eigenvectors().col(0).cwiseAbs().maxCoeff(&j);
  return m.names[j];
}

struct Selected {
  std::vector<int> set;
  int swaps = 0, passes = 0;
};

// The task value of a scaled covariance.
double TaskValue(const PlanTask& task, const Eigen::MatrixXd& cov_scaled) {
  return task.value(kScaled * kScaled * cov_scaled);
}

// Exchange passes on the task value (PlanCriterion::kTaskOptimal): each chosen pose in turn
// against the `screen` admissible candidates that lower tr(W Σ) most, each evaluated exactly.
void ExchangeOnTask(const Model& m, const PlanOptions& o, int threads, Design* d, Selected* out,
                    std::vector<uint8_t>* in_set, std::vector<int>* count) {
  const PlanTask& task = *o.task;
  d->weight = kScaled * kScaled * task.weight;  // tr(W Σ_SI) = tr(W_scaled Σ_scaled)
  const int nc = static_cast<int>(m.rows.size());
  std::vector<double> screen(nc);
  for (out->passes = 0; out->passes < o.max_exchange_passes;) {
    ++out->passes;
    int swaps = 0;
    for (size_t k = 0; k < out->set.size(); ++k) {
      const int old = out->set[k];
      d->Remove(old);
      (*in_set)[old] = 0;
      for (int i = 0; i < m.cameras; ++i) (*count)[i] -= m.seen[old][i];
      std::fill(screen.begin(), screen.end(), -std::numeric_limits<double>::infinity());
      util::ParallelFor(nc, threads, [&](int64_t b, int64_t e) {
        for (int64_t c = b; c < e; ++c) {
          if ((*in_set)[c] ||
              !Admissible(m, static_cast<int>(c), *count, 0, o.min_views_per_camera)) {
            continue;
          }
          screen[c] = d->ScreenGain(static_cast<int>(c));
        }
      });
      std::vector<int> order;
      for (int c = 0; c < nc; ++c) {
        if (std::isfinite(screen[c]) && c != old) order.push_back(c);
      }
      const size_t keep = std::min(order.size(), static_cast<size_t>(std::max(0, task.screen)));
      std::partial_sort(order.begin(), order.begin() + keep, order.end(),
                        [&](int a, int b) { return screen[a] > screen[b]; });
      order.resize(keep);
      order.insert(order.begin(), old);  // the pose it would replace, first
      std::vector<double> value(order.size());
      util::ParallelFor(static_cast<int64_t>(order.size()), threads, [&](int64_t b, int64_t e) {
        for (int64_t j = b; j < e; ++j) value[j] = TaskValue(task, d->CovarianceWith(order[j]));
      });
      int chosen = old;
      double best = value[0];
      for (size_t j = 1; j < order.size(); ++j) {
        if (value[j] > best + 1e-9 * std::max(1.0, std::abs(best))) {
          best = value[j];
          chosen = order[j];
        }
      }
      out->set[k] = chosen;
      (*in_set)[chosen] = 1;
      for (int i = 0; i < m.cameras; ++i) (*count)[i] += m.seen[chosen][i];
      d->Add(chosen);
      swaps += chosen != old;
    }
    out->swaps += swaps;
    if (swaps == 0) break;
  }
}

// Greedy selection of n poses, then exchange passes. With `enough`, the greedy growth stops at
// the first set it accepts and no exchange follows (an upper bound for the target search).
Selected Select(const Model& m, int n, const PlanOptions& o,
                const std::function<bool(const std::vector<int>&)>& enough = nullptr) {
  const bool task = o.criterion == PlanCriterion::kTaskOptimal;
  if (task && !enough) {
    // The D- and A-optimal plans; from the one with the larger task value, exchange on it.
    PlanOptions base = o;
    Selected best;
    double best_value = -std::numeric_limits<double>::infinity();
    for (PlanCriterion c : {PlanCriterion::kDOptimal, PlanCriterion::kAOptimal}) {
      base.criterion = c;
      Selected s = Select(m, n, base);
      Design sd;
      sd.model = &m;
      sd.Init();
      for (int p : s.set) sd.F.noalias() += m.rows[p].transpose() * m.rows[p];
      sd.Recompute();
      const double v = TaskValue(*o.task, sd.Finv);
      if (v > best_value) {
        best_value = v;
        best = std::move(s);
      }
    }
    Design d;
    d.model = &m;
    d.Init();
    std::vector<uint8_t> in_set(m.rows.size(), 0);
    std::vector<int> count(m.cameras, 0);
    for (int p : best.set) {
      d.F.noalias() += m.rows[p].transpose() * m.rows[p];
      in_set[p] = 1;
      for (int i = 0; i < m.cameras; ++i) count[i] += m.seen[p][i];
    }
    d.Recompute();
    const int swaps = best.swaps, passes = best.passes;
    ExchangeOnTask(m, o, util::ResolveThreads(o.threads), &d, &best, &in_set, &count);
    best.swaps += swaps;
    best.passes += passes;
    return best;
  }
  Design d;
  d.model = &m;
  d.criterion = task ? PlanCriterion::kDOptimal : o.criterion;  // the task's greedy growth is D
  d.Init();
  const int threads = util::ResolveThreads(o.threads);
  std::vector<uint8_t> in_set(m.rows.size(), 0);
  std::vector<int> count(m.cameras, 0);
  Selected out;
  for (int k = 0; k < n; ++k) {
    const auto [best, gain] =
        BestCandidate(d, in_set, count, n - k - 1, o.min_views_per_camera, threads);
    if (best < 0) {
      int weakest = 0;
      for (int i = 1; i < m.cameras; ++i) weakest = count[i] < count[weakest] ? i : weakest;
      throw InputError("the candidates cannot give every camera " +
                       std::to_string(o.min_views_per_camera) + " of " + std::to_string(n) +
                       " poses (camera " + std::to_string(weakest + 1) +
                       " sees too few): widen the box, lower " + Param("image_margin") + " or " +
                       Param("min_cameras") + ", or plan more poses");
    }
    out.set.push_back(best);
    in_set[best] = 1;
    for (int i = 0; i < m.cameras; ++i) count[i] += m.seen[best][i];
    d.Add(best);
    if (enough && static_cast<int>(out.set.size()) >= o.min_views_per_camera && enough(out.set)) {
      return out;
    }
  }
  if (enough) return out;
  // Exchange: each chosen pose in turn against every admissible candidate.
  for (out.passes = 0; out.passes < o.max_exchange_passes;) {
    ++out.passes;
    int swaps = 0;
    for (size_t k = 0; k < out.set.size(); ++k) {
      const int old = out.set[k];
      d.Remove(old);
      in_set[old] = 0;
      for (int i = 0; i < m.cameras; ++i) count[i] -= m.seen[old][i];
      const double keep = d.Gain(old);
      const auto [best, gain] = BestCandidate(d, in_set, count, 0, o.min_views_per_camera, threads);
      const int chosen =
          best >= 0 && gain > keep + 1e-9 * std::max(1.0, std::abs(keep)) ? best : old;
      out.set[k] = chosen;
      in_set[chosen] = 1;
      for (int i = 0; i < m.cameras; ++i) count[i] += m.seen[chosen][i];
      d.Add(chosen);
      swaps += chosen != old;
    }
    out.swaps += swaps;
    if (swaps == 0) break;
  }
  return out;
}

// The tilt of a tool orientation from the base: the rotation vector of Q · base⁻¹ (Q =
// Exp(ω) · base, as RandomTilt turns it).
Eigen::Vector3d TiltOf(const Eigen::Quaterniond& q, const Eigen::Quaterniond& base) {
  const Eigen::AngleAxisd aa((q * base.inverse()).normalized());
  return aa.angle() * aa.axis();
}
Eigen::Quaterniond FromTilt(const Eigen::Vector3d& w, const Eigen::Quaterniond& base) {
  const double a = w.norm();
  return a > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(a, w / a) * base) : base;
}

struct Refined {
  std::vector<PlanPose> poses;
  int sweeps = 0, moves = 0;
};

// Continuous refinement of the poses `start` (plan.h, "Refinement"): compass search within the
// box (and the tilt ball) on the criterion of `o` (D, A or MV).
Refined RefinePoses(const geometry::Rig& nominal, const std::vector<PlanPose>& start,
                    const PlanOptions& o) {
  const CandidateOptions& region = o.refine_region;
  Refined out;
  out.poses = start;
  const int n_poses = static_cast<int>(start.size());
  Model cur = BuildModel(nominal, out.poses, o);
  std::vector<Eigen::Vector3d> point(n_poses), tilt(n_poses, Eigen::Vector3d::Zero());
  for (int k = 0; k < n_poses; ++k) {
    point[k] = TrackedPoint(out.poses[k], o);
    if (o.orientations) tilt[k] = TiltOf(out.poses[k].orientation, region.base_orientation);
  }
  const double max_tilt = o.orientations ? region.max_tilt_deg * util::kDegToRad : 0.0;
  const Eigen::Vector3d side = region.box_max - region.box_min;
  const auto pose_of = [&](const Eigen::Vector3d& r, const Eigen::Vector3d& w) {
    PlanPose p;
    if (o.orientations) {
      p.orientation = FromTilt(w, region.base_orientation);
      p.position = r - p.orientation * o.tool_offset;
    } else {
      p.position = r;
    }
    return p;
  };
  Design d;
  d.model = &cur;
  d.criterion = o.criterion;
  d.Init();
  std::vector<int> count(cur.cameras, 0);
  for (int k = 0; k < n_poses; ++k) {
    d.F.noalias() += cur.rows[k].transpose() * cur.rows[k];
    for (int i = 0; i < cur.cameras; ++i) count[i] += cur.seen[k][i];
  }
  d.Recompute();
  int at_step = 0;  // sweeps at this step
  for (double step = o.refine_first_step;
       step >= o.refine_last_step && out.sweeps < o.refine_max_sweeps;) {
    ++out.sweeps;
    ++at_step;
    bool moved = false;
    for (int k = 0; k < n_poses; ++k) {
      d.F.noalias() -= cur.rows[k].transpose() * cur.rows[k];
      d.Recompute();
      for (int i = 0; i < cur.cameras; ++i) count[i] -= cur.seen[k][i];
      const double keep = d.GainOfRows(cur.rows[k]);
      // The trials: ± a step along each coordinate of the point, then of the tilt.
      std::vector<PlanPose> trials;
      std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> at;
      for (int a = 0; a < (max_tilt > 0 ? 6 : 3); ++a) {
        for (double sign : {1.0, -1.0}) {
          Eigen::Vector3d r = point[k], w = tilt[k];
          if (a < 3) {
            r[a] = std::clamp(r[a] + sign * step * side[a], region.box_min[a], region.box_max[a]);
            if (r[a] == point[k][a]) continue;
          } else {
            w[a - 3] += sign * step * max_tilt;
            if (w.norm() > max_tilt) w *= max_tilt / w.norm();
            if ((w - tilt[k]).norm() < 1e-12) continue;
          }
          trials.push_back(pose_of(r, w));
          at.emplace_back(r, w);
        }
      }
      int best = -1;
      double best_gain = keep + 1e-9 * std::max(1.0, std::abs(keep));
      Model trial;
      if (!trials.empty()) trial = BuildModel(nominal, trials, o);
      bool missing = false;  // a camera saw no trial: its Jacobian is left out (problem.h)
      for (size_t t = 0; t < trials.size(); ++t)
        missing |= trial.usable[t] && trial.rows[t].rows() == 0;
      if (missing) {  // again beside the current poses, which every camera sees
        std::vector<PlanPose> with = trials;
        with.insert(with.end(), out.poses.begin(), out.poses.end());
        trial = BuildModel(nominal, with, o);
      }
      for (size_t t = 0; t < trials.size(); ++t) {
        bool admissible = trial.usable[t];
        for (int i = 0; i < cur.cameras && admissible; ++i) {
          admissible = count[i] + trial.seen[t][i] >= o.min_views_per_camera;
        }
        if (!admissible) continue;
        const double gain = d.GainOfRows(trial.rows[t]);
        if (gain > best_gain) {
          best_gain = gain;
          best = static_cast<int>(t);
        }
      }
      if (best >= 0) {
        out.poses[k] = trials[best];
        point[k] = at[best].first;
        tilt[k] = at[best].second;
        cur.rows[k] = trial.rows[best];
        cur.seen[k] = trial.seen[best];
        ++out.moves;
        moved = true;
      }
      d.F.noalias() += cur.rows[k].transpose() * cur.rows[k];
      d.Recompute();
      for (int i = 0; i < cur.cameras; ++i) count[i] += cur.seen[k][i];
    }
    if (!moved || at_step >= o.refine_sweeps_per_step) {
      step *= 0.5;
      at_step = 0;
    }
  }
  return out;
}

// The criterion value of CalibrationPlan::criterion_value for a prediction.
double CriterionValue(const PlanPrediction& p, const PlanOptions& o) {
  switch (o.criterion) {
    case PlanCriterion::kDOptimal:
      return p.log_det;
    case PlanCriterion::kAOptimal:
      return p.centre_trace_mm2;
    case PlanCriterion::kTaskOptimal:
      return p.determined ? o.task->value(p.covariance) : NAN;
    case PlanCriterion::kMvOptimal:
      return 1e3 * p.max_centre_std_m;
  }
  return NAN;
}

// Poses within 1 mm (tracked point and logged position) and 1° of another.
int CoincidentPoses(const std::vector<PlanPose>& poses, const PlanOptions& o) {
  int out = 0;
  for (size_t a = 0; a < poses.size(); ++a) {
    for (size_t b = 0; b < poses.size(); ++b) {
      if (a == b) continue;
      const bool close = (poses[a].position - poses[b].position).norm() <= 1e-3 &&
                         (TrackedPoint(poses[a], o) - TrackedPoint(poses[b], o)).norm() <= 1e-3 &&
                         (!o.orientations || poses[a].orientation.angularDistance(
                                                 poses[b].orientation) <= util::kDegToRad);
      if (close) {
        ++out;
        break;
      }
    }
  }
  return out;
}

}  // namespace

PlanCriterion ParsePlanCriterion(const std::string& text) {
  return static_cast<PlanCriterion>(util::ParseChoice("criterion", text, PlanCriterionNames()));
}
std::vector<std::string> PlanCriterionNames() {
  return {"d-optimal", "a-optimal", "task-optimal", "mv-optimal"};
}
std::string ToString(PlanCriterion criterion) {
  return PlanCriterionNames()[static_cast<int>(criterion)];
}

void PlanParameters(const geometry::Rig& nominal, bool orientations,
                    std::vector<std::string>* names, std::vector<std::string>* units) {
  names->clear();
  units->clear();
  for (const geometry::Camera& cam : nominal.cameras) {
    names->insert(names->end(), {cam.name + ".rx", cam.name + ".ry", cam.name + ".rz",
                                 cam.name + ".cx", cam.name + ".cy", cam.name + ".cz"});
    units->insert(units->end(), {"rad", "rad", "rad", "m", "m", "m"});
  }
  if (orientations) {
    names->insert(names->end(), {"tool.x", "tool.y", "tool.z"});
    units->insert(units->end(), {"m", "m", "m"});
  }
}

void CandidateOptions::Check() const {
  for (int k = 0; k < 3; ++k) {
    Require(std::isfinite(box_min[k]) && std::isfinite(box_max[k]) && box_min[k] <= box_max[k],
            Param("box") + ": each range A:B needs finite A <= B (metres)");
  }
  for (int k = 0; k < 3; ++k) {
    Require(box_max[k] > box_min[k], Param("box") + ": empty along " + "xyz"[k] +
                                         ": every range A:B needs A < B (a flat box cannot "
                                         "determine the cameras)");
  }
  Require(count >= 1 && count <= 10000000, Param("candidates_count") + ": must be in 1..10000000");
  Require(std::isfinite(max_tilt_deg) && max_tilt_deg >= 0 && max_tilt_deg <= 180,
          Param("max_tilt") + ": must be within [0, 180] degrees");
  Require(tool_offset.allFinite(), Param("tool_offset") + ": must be finite");
}

std::vector<PlanPose> SampleCandidates(const CandidateOptions& o) {
  o.Check();
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<PlanPose> out;
  const auto add = [&](const Eigen::Vector3d& r) {
    PlanPose p;
    if (o.orientations) {
      p.orientation = RandomTilt(rng, o.max_tilt_deg, o.base_orientation);
      p.position = r - p.orientation * o.tool_offset;
    } else {
      p.position = r;
    }
    out.push_back(std::move(p));
  };
  if (o.lattice) {
    const int turns = o.orientations ? std::clamp(o.count / 27, 1, 8) : 1;
    for (int i = 0; i < 27; ++i) {
      Eigen::Vector3d r;
      for (int k = 0, j = i; k < 3; ++k, j /= 3) {
        r[k] = o.box_min[k] + 0.5 * (j % 3) * (o.box_max[k] - o.box_min[k]);
      }
      for (int t = 0; t < turns; ++t) add(r);
    }
  }
  for (int n = 0; n < o.count; ++n) {
    Eigen::Vector3d r;
    for (int k = 0; k < 3; ++k) r[k] = o.box_min[k] + (o.box_max[k] - o.box_min[k]) * unit(rng);
    add(r);
  }
  return out;
}

std::vector<PlanPose> CandidatesFromLog(const io::MotionLog& log) {
  std::vector<PlanPose> out;
  for (const io::MotionSample& s : log.samples) {
    PlanPose p;
    p.position = s.position;
    p.orientation = s.orientation;
    p.line = s.line;
    for (const auto& uv : s.pixels) p.observed.push_back(uv.has_value());
    out.push_back(std::move(p));
  }
  return out;
}

void PlanOptions::Check() const {
  Require(poses >= 1 && poses <= 100000, Param("poses") + ": N must be in 1..100000");
  Require(std::isfinite(target_std_m) && target_std_m >= 0, Param("target_std") + ": must be >= 0");
  Require(std::isfinite(target_rot_rad) && target_rot_rad >= 0,
          Param("target_rot") + ": must be >= 0");
  Require(std::isfinite(target_quantile) && target_quantile >= 0 && target_quantile < 1,
          Param("target_quantile") + ": must be in [0, 1)");
  Require(std::isfinite(noise_px) && noise_px > 0, Param("noise_px") + ": must be > 0");
  Require(std::isfinite(lost_fraction) && lost_fraction >= 0 && lost_fraction < 1,
          Param("glitch_rate") + ": the fraction of observations lost must be in [0, 1)");
  Require(std::isfinite(image_margin_px) && image_margin_px >= 0,
          Param("image_margin") + ": must be >= 0 px");
  Require(min_cameras >= 0, Param("min_cameras") + ": must be >= 0");
  Require(min_views_per_camera >= 1, Param("min_views") + ": must be >= 1");
  Require(tool_offset.allFinite(), Param("tool_offset") + ": must be finite");
  Require(max_exchange_passes >= 0, "exchange passes must be >= 0");
  Require(criterion != PlanCriterion::kTaskOptimal || (task && task->value),
          Param("criterion") + ": task-optimal needs a task (" + Param("region") + ")");
  Require(!task || task->screen >= 1, Param("task_screen") + ": must be >= 1");
  if (refine) {
    Require(criterion != PlanCriterion::kTaskOptimal,
            Param("refine") + ": not for task-optimal (its plan stays discrete; " +
                Param("no_refine") + ")");
    refine_region.Check();
    Require(std::isfinite(refine_first_step) && refine_first_step > 0 && refine_first_step <= 1,
            Param("refine") + ": the first step must be in (0, 1] of the box side");
    Require(std::isfinite(refine_last_step) && refine_last_step > 0 &&
                refine_last_step <= refine_first_step,
            Param("refine") + ": the last step must be in (0, first step]");
    Require(refine_max_sweeps >= 0, Param("refine") + ": sweeps must be >= 0");
    Require(refine_sweeps_per_step >= 1, Param("refine") + ": sweeps per step must be >= 1");
  }
}

PlanPrediction PredictPlan(const geometry::Rig& nominal, const std::vector<PlanPose>& poses,
                           const PlanOptions& options) {
  options.Check();
  const Model m = BuildModel(nominal, poses, options);
  std::vector<int> all(poses.size());
  for (size_t p = 0; p < poses.size(); ++p) all[p] = static_cast<int>(p);
  return Predict(m, all);
}

namespace {

// Counts the usable candidates of plan->candidates into `plan`, and checks that every camera sees
// enough usable candidates and that N is within what calibrate needs and the candidates allow.
void CheckCandidates(const Model& m, const geometry::Rig& nominal, const PlanOptions& options,
                     CalibrationPlan* plan) {
  std::vector<int> views(m.cameras, 0);
  for (size_t c = 0; c < static_cast<size_t>(plan->candidates); ++c) {
    plan->usable += m.usable[c];
    for (int i = 0; i < m.cameras; ++i) views[i] += m.usable[c] && m.seen[c][i];
  }
  const int need_cams = options.min_cameras > 0 ? options.min_cameras : m.cameras;
  for (int i = 0; i < m.cameras; ++i) {
    Require(views[i] >= options.min_views_per_camera,
            Param("candidates") + ": camera '" + nominal.cameras[i].name + "' sees " +
                std::to_string(views[i]) + " usable candidate poses (seen by " +
                std::to_string(need_cams) + " cameras" +
                (options.image_margin_px > 0
                     ? ", " + std::to_string(options.image_margin_px) + " px inside the image"
                     : std::string()) +
                "); calibrate needs " + std::to_string(options.min_views_per_camera) +
                ": move or widen the box");
  }
  // Calibrate needs every camera to see min_views poses: N below that cannot work.
  const int n_min = options.min_views_per_camera;
  Require(options.poses >= n_min, Param("poses") + ": N = " + std::to_string(options.poses) +
                                      " is below the " + std::to_string(n_min) +
                                      " poses calibrate needs (every camera must see " +
                                      std::to_string(n_min) + ")");
  Require(options.poses <= plan->usable, Param("poses") + ": N = " + std::to_string(options.poses) +
                                             " but only " + std::to_string(plan->usable) + " of " +
                                             std::to_string(plan->candidates) +
                                             " candidates are usable");
}

// The plans of one set of candidates: of n poses, and the fewest that meet the targets.
class Planner {
 public:
  // A plan of n poses: the exchange's, then (with refine) refined; its poses and prediction.
  struct Solution {
    Selected sel;
    std::vector<PlanPose> poses;
    PlanPrediction prediction;
    Refined refined;
  };

  Planner(const Model& m, const geometry::Rig& nominal, const std::vector<PlanPose>& candidates,
          const PlanOptions& options)
      : m_(m), nominal_(nominal), candidates_(candidates), options_(options) {}

  Solution Discrete(Selected s) const {
    Solution out;
    out.sel = std::move(s);
    for (int c : out.sel.set) out.poses.push_back(candidates_[c]);
    out.prediction = Predict(m_, out.sel.set);
    return out;
  }

  Solution Solve(int n) const {
    Solution out = Discrete(Select(m_, n, options_));
    if (!options_.refine || !out.prediction.determined) return out;
    out.refined = RefinePoses(nominal_, out.poses, options_);
    out.poses = out.refined.poses;
    std::vector<int> all(out.poses.size());
    std::iota(all.begin(), all.end(), 0);
    out.prediction = Predict(BuildModel(nominal_, out.poses, options_), all);
    return out;
  }

  // The σ a calibration of a selection will report, at the target quantile of its noise
  // estimate.
  double Inflation(const PlanPrediction& p) const {
    const double nu = 2.0 * p.observations * (1.0 - options_.lost_fraction) - m_.n;
    return NoiseEstimateQuantile(options_.target_quantile, nu);
  }

  // A prediction that meets every target given.
  bool Accepts(const PlanPrediction& p) const {
    if (!p.determined) return false;
    if (options_.target_std_m > 0 && p.max_centre_std_m * Inflation(p) > options_.target_std_m) {
      return false;
    }
    if (options_.target_rot_rad > 0 &&
        p.max_rotation_std_rad * Inflation(p) > options_.target_rot_rad) {
      return false;
    }
    return !options_.target_accepts || options_.target_accepts(p);
  }

  // The fewest poses whose plan meets the targets (plan->target_met), else the best plan of
  // options.poses with a warning. Greedy growth until it meets the target bounds N from above
  // (the exchange passes, and refinement, usually do better at a given N); then the smallest N
  // whose plan (exchanged, and refined with refine) meets it.
  Solution SolveForTarget(CalibrationPlan* plan) const {
    plan->target = true;
    const auto meets = [&](const Solution& s) { return Accepts(s.prediction); };
    const Solution grown =
        Discrete(Select(m_, options_.poses, options_,
                        [&](const std::vector<int>& set) { return Accepts(Predict(m_, set)); }));
    int lo = options_.min_views_per_camera - 1, hi = static_cast<int>(grown.sel.set.size());
    Solution hi_sol = Solve(hi);
    if (!meets(hi_sol) && meets(grown)) hi_sol = grown;  // exchange pursues its own criterion
    if (!meets(hi_sol)) {
      plan->warnings.push_back("the target is not met with " + std::to_string(options_.poses) +
                               " poses (poses is the most tried): the plan is the best of that "
                               "size");
      return hi_sol;
    }
    plan->target_met = true;
    Solution sol = std::move(hi_sol);
    // Down from the greedy bound in growing steps (the refined plans usually need only a
    // few poses fewer), then a binary search between the last failure and the last success:
    // lo fails (or is below the minimum), hi meets.
    for (int step = 1; hi - lo > 1; step *= 2) {
      const int mid = std::max(lo + 1, hi - step);
      Solution s = Solve(mid);
      if (!meets(s)) {
        lo = mid;
        break;
      }
      hi = mid;
      sol = std::move(s);
    }
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      Solution s = Solve(mid);
      if (meets(s)) {
        hi = mid;
        sol = std::move(s);
      } else {
        lo = mid;
      }
    }
    return sol;
  }

  // The plan's numbers from the chosen solution: its prediction (which must determine every
  // parameter), inflation, criterion values, refinement counts, and its poses in path order.
  void Describe(const Solution& sol, CalibrationPlan* plan) const {
    const Selected& sel = sol.sel;
    plan->prediction = sol.prediction;
    if (!plan->prediction.determined) {
      throw InputError(
          Param("candidates") + ": " + std::to_string(sel.set.size()) +
          " poses from these candidates cannot determine " + WeakestOf(m_, sel.set) +
          (options_.orientations ? " (the tool offset needs tilted orientations)" : "") +
          ": widen the box or the tilt range");
    }
    plan->target_inflation = options_.target_std_m > 0 || options_.target_rot_rad > 0
                                 ? Inflation(plan->prediction)
                                 : 1.0;
    plan->criterion_value = CriterionValue(plan->prediction, options_);
    plan->refined = options_.refine && sol.refined.sweeps > 0;
    if (plan->refined) {
      plan->refine_sweeps = sol.refined.sweeps;
      plan->refine_moves = sol.refined.moves;
      plan->criterion_value_unrefined = CriterionValue(Predict(m_, sel.set), options_);
      for (size_t k = 0; k < sel.set.size(); ++k) {
        plan->moved_poses +=
            (sol.poses[k].position - candidates_[sel.set[k]].position).norm() > 0 ||
            (sol.poses[k].orientation.coeffs() - candidates_[sel.set[k]].orientation.coeffs())
                    .norm() > 0;
      }
    } else {
      plan->criterion_value_unrefined = plan->criterion_value;
    }
    plan->coincident_poses = CoincidentPoses(sol.poses, options_);
    plan->greedy_swaps = sel.swaps;
    plan->exchange_passes = sel.passes;
    std::vector<Eigen::Vector3d> points;
    for (const PlanPose& p : sol.poses) points.push_back(p.position);
    const std::vector<int> order =
        ShortPath(points, &plan->path_length_m, &plan->path_length_nearest_m);
    for (int k : order) {
      plan->chosen.push_back(sel.set[k]);
      plan->poses.push_back(sol.poses[k]);
    }
  }

 private:
  const Model& m_;
  const geometry::Rig& nominal_;
  const std::vector<PlanPose>& candidates_;
  const PlanOptions& options_;
};

}  // namespace

CalibrationPlan PlanCalibration(const geometry::Rig& nominal,
                                const std::vector<PlanPose>& candidates,
                                const PlanOptions& options) {
  options.Check();
  const auto t0 = std::chrono::steady_clock::now();
  Require(!candidates.empty(), Param("candidates") + ": none given");
  const Model m = BuildModel(nominal, candidates, options);
  CalibrationPlan plan;
  plan.candidates = static_cast<int>(candidates.size());
  CheckCandidates(m, nominal, options, &plan);
  const Planner planner(m, nominal, candidates, options);
  const bool target = options.target_std_m > 0 || options.target_rot_rad > 0 ||
                      static_cast<bool>(options.target_accepts);
  planner.Describe(target ? planner.SolveForTarget(&plan) : planner.Solve(options.poses), &plan);
  plan.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return plan;
}

double PathLength(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& order) {
  double len = 0;
  for (size_t k = 1; k < order.size(); ++k) len += (points[order[k]] - points[order[k - 1]]).norm();
  return len;
}

std::vector<int> ShortPath(const std::vector<Eigen::Vector3d>& points, double* length,
                           double* nearest_neighbour_length) {
  const int n = static_cast<int>(points.size());
  std::vector<int> best;
  double best_len = std::numeric_limits<double>::infinity();
  for (int start = 0; start < n; ++start) {
    std::vector<int> order = {start};
    std::vector<uint8_t> used(n, 0);
    used[start] = 1;
    for (int k = 1; k < n; ++k) {
      int next = -1;
      for (int j = 0; j < n; ++j) {
        if (!used[j] && (next < 0 || (points[j] - points[order.back()]).squaredNorm() <
                                         (points[next] - points[order.back()]).squaredNorm())) {
          next = j;
        }
      }
      used[next] = 1;
      order.push_back(next);
    }
    const double len = PathLength(points, order);
    if (len < best_len) {
      best_len = len;
      best = order;
    }
  }
  if (nearest_neighbour_length) *nearest_neighbour_length = n > 0 ? best_len : 0.0;
  // 2-opt on the open path: reverse order[i..j] when that shortens it.
  const auto d = [&](int a, int b) { return (points[best[a]] - points[best[b]]).norm(); };
  for (bool improved = n > 2; improved;) {
    improved = false;
    for (int i = 0; i < n - 1; ++i) {
      for (int j = i + 1; j < n; ++j) {
        double before = 0, after = 0;
        if (i > 0) {
          before += d(i - 1, i);
          after += d(i - 1, j);
        }
        if (j < n - 1) {
          before += d(j, j + 1);
          after += d(i, j + 1);
        }
        if (after < before - 1e-12) {
          std::reverse(best.begin() + i, best.begin() + j + 1);
          improved = true;
        }
      }
    }
  }
  if (length) *length = n > 0 ? PathLength(points, best) : 0.0;
  return best;
}

std::string PlanToCsv(const CalibrationPlan& plan, bool orientations,
                      const std::vector<std::string>& comments) {
  std::string out;
  for (const std::string& c : comments) out += "# " + c + "\n";
  out += orientations ? "x,y,z,qw,qx,qy,qz\n" : "x,y,z\n";
  char buf[256];
  for (const PlanPose& p : plan.poses) {
    std::snprintf(buf, sizeof buf, "%.9f,%.9f,%.9f", p.position.x(), p.position.y(),
                  p.position.z());
    out += buf;
    if (orientations) {
      const Eigen::Quaterniond q = p.orientation.normalized();
      std::snprintf(buf, sizeof buf, ",%.9f,%.9f,%.9f,%.9f", q.w(), q.x(), q.y(), q.z());
      out += buf;
    }
    out += "\n";
  }
  return out;
}

nlohmann::json PlanJson(const CalibrationPlan& plan, const PlanOptions& options) {
  nlohmann::json j;
  j["format"] = "vergence.calibration-plan/1";
  j["criterion"] = ToString(options.criterion);
  j["noise_px"] = options.noise_px;
  j["lost_fraction"] = options.lost_fraction;
  j["image_margin_px"] = options.image_margin_px;
  j["orientations"] = options.orientations;
  j["candidates"] = plan.candidates;
  j["usable_candidates"] = plan.usable;
  j["poses"] = static_cast<int>(plan.poses.size());
  j["path_length_m"] = plan.path_length_m;
  j["path_length_nearest_neighbour_m"] = plan.path_length_nearest_m;
  j["log_det_information"] = plan.prediction.log_det;
  j["centre_variance_sum_mm2"] = plan.prediction.centre_trace_mm2;
  j["max_centre_std_mm"] = 1e3 * plan.prediction.max_centre_std_m;
  j["max_rotation_std_deg"] = util::kRadToDeg * plan.prediction.max_rotation_std_rad;
  j["exchange_passes"] = plan.exchange_passes;
  j["exchange_swaps"] = plan.greedy_swaps;
  j["views_per_camera"] = plan.prediction.views;
  j["refine"] = {{"enabled", options.refine},
                 {"sweeps", plan.refine_sweeps},
                 {"moves", plan.refine_moves},
                 {"moved_poses", plan.moved_poses},
                 {"criterion_value", plan.criterion_value},
                 {"criterion_value_unrefined", plan.criterion_value_unrefined}};
  j["coincident_poses"] = plan.coincident_poses;
  if (plan.target) {
    j["target"] = {{"std_mm", options.target_std_m > 0 ? nlohmann::json(1e3 * options.target_std_m)
                                                       : nlohmann::json(nullptr)},
                   {"rot_deg", options.target_rot_rad > 0
                                   ? nlohmann::json(util::kRadToDeg * options.target_rot_rad)
                                   : nlohmann::json(nullptr)},
                   {"quantile", options.target_quantile},
                   {"inflation", plan.target_inflation},
                   {"met", plan.target_met}};
  } else {
    j["target"] = nullptr;
  }
  nlohmann::json params = nlohmann::json::array();
  for (size_t k = 0; k < plan.prediction.parameter_names.size(); ++k) {
    const bool rad = plan.prediction.parameter_units[k] == "rad";
    params.push_back(
        {{"name", plan.prediction.parameter_names[k]},
         {"unit", rad ? "deg" : "mm"},
         {"sigma", plan.prediction.Sigma(static_cast<int>(k)) * (rad ? util::kRadToDeg : 1e3)}});
  }
  j["parameters"] = params;
  nlohmann::json poses = nlohmann::json::array();
  for (size_t k = 0; k < plan.poses.size(); ++k) {
    const PlanPose& p = plan.poses[k];
    nlohmann::json e = {{"position", {p.position.x(), p.position.y(), p.position.z()}},
                        {"candidate", plan.chosen[k]}};
    if (options.orientations) {
      const Eigen::Quaterniond q = p.orientation.normalized();
      e["orientation"] = {q.w(), q.x(), q.y(), q.z()};
    }
    if (p.line > 0) e["line"] = p.line;
    poses.push_back(e);
  }
  j["plan"] = poses;
  j["warnings"] = plan.warnings;
  j["seconds"] = plan.seconds;
  return j;
}

io::MotionLog PlanMotionLog(const std::vector<PlanPose>& poses, bool orientations) {
  io::MotionLog log;
  log.has_orientations = orientations;
  for (size_t k = 0; k < poses.size(); ++k) {
    io::MotionSample s;
    s.t = static_cast<double>(k);
    s.position = poses[k].position;
    s.orientation = poses[k].orientation;
    log.samples.push_back(s);
  }
  return log;
}

}  // namespace vergence::planning
