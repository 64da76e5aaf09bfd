#include "vergence/calibration/streaming.h"

#include <ceres/jet.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "vergence/calibration/reprojection_error.h"
#include "vergence/util/parallel.h"

namespace vergence::calibration::internal {
namespace {

// Observations a chunk: partial sums per chunk, added in chunk order.
constexpr int64_t kChunk = 16384;
// Columns of one camera (6 pose, 4 intrinsics, 5 distortion) and of the shared block (a tool
// point: 3; the board: 6).
constexpr int kMaxCameraCols = 15;
constexpr int kMaxSharedCols = 6;

// What a pass needs of each camera, computed once a pass.
struct CameraCache {
  Eigen::Matrix3d R;            // cam_from_world
  bool jet12 = false;           // k or d free: derivatives with respect to them
  std::array<int, 5> free_d{};  // the free distortion terms' indices
  int num_free_d = 0;
};

Eigen::Matrix3d Cross(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// π(P; k, d) − observed with its derivatives with respect to (P, k, d) (N = 12) or P (N = 3):
// the arithmetic of ProjectToPixel from the point in the camera on.
template <int N>
void Project(const double* P, const CamState& cs, const Eigen::Vector2d& observed, double r[2],
             Eigen::Matrix<double, 2, 12>* d_res) {
  using J = ceres::Jet<double, N>;
  J p[3];
  for (int i = 0; i < 3; ++i) p[i] = J(P[i], i);
  J k[4], d[8];
  for (int i = 0; i < 4; ++i) k[i] = N == 12 ? J(cs.k[i], 3 + i) : J(cs.k[i]);
  for (int i = 0; i < 5; ++i) d[i] = N == 12 ? J(cs.d[i], 7 + i) : J(cs.d[i]);
  for (int i = 0; i < 3; ++i) d[5 + i] = J(cs.k456[i]);
  const J x = p[0] / p[2], y = p[1] / p[2];
  const geometry::Distortion<J> dist = geometry::Distort(d, x, y);
  const J u = k[0] * dist.xd + J(cs.skew) * dist.yd + k[2];
  const J v = k[1] * dist.yd + k[3];
  r[0] = u.a - observed.x();
  r[1] = v.a - observed.y();
  d_res->setZero();
  for (int j = 0; j < N; ++j) {
    (*d_res)(0, j) = u.v[j];
    (*d_res)(1, j) = v.v[j];
  }
}

// One observation: its residual and, with `jc`, its tangent Jacobian in the camera's columns
// (jc) and the shared block's (js, *ns columns: 0 when the tracked point is constant).
bool EvaluateObservation(const CalibrationData& data, const State& s,
                         const std::vector<CameraCache>& cache, const Eigen::Matrix3d& board_R,
                         const CalibrationObservation& o, double r[2],
                         Eigen::Matrix<double, 2, kMaxCameraCols>* jc,
                         Eigen::Matrix<double, 2, kMaxSharedCols>* js, int* ns) {
  const CamState& cs = s.cams[o.camera];
  const CameraCache& cc = cache[o.camera];
  double p_in_tool[3] = {0, 0, 0};
  if (s.board) {
    const Eigen::Vector3d& X = s.board_points[o.point];
    ceres::UnitQuaternionRotatePoint(s.board_q, X.data(), p_in_tool);
    for (int j = 0; j < 3; ++j) p_in_tool[j] += s.board_t[j];
  } else if (data.has_orientations) {
    for (int j = 0; j < 3; ++j) p_in_tool[j] = s.tools[o.point][j];
  }
  double rw[3];
  const Eigen::Vector3d& x = data.positions[o.sample];
  if (data.has_orientations) {
    const Eigen::Quaterniond& qt = data.orientations[o.sample];
    const double q[4] = {qt.w(), qt.x(), qt.y(), qt.z()};
    double rotated[3];
    ceres::UnitQuaternionRotatePoint(q, p_in_tool, rotated);
    for (int j = 0; j < 3; ++j) rw[j] = x[j] + rotated[j];
  } else {
    for (int j = 0; j < 3; ++j) rw[j] = x[j];
  }
  const double rc[3] = {rw[0] - cs.c[0], rw[1] - cs.c[1], rw[2] - cs.c[2]};
  double P[3];
  ceres::UnitQuaternionRotatePoint(cs.q, rc, P);
  Eigen::Matrix<double, 2, 12> d_res;
  if (cc.jet12) {
    Project<12>(P, cs, o.uv, r, &d_res);
  } else {
    Project<3>(P, cs, o.uv, r, &d_res);
  }
  if (!std::isfinite(r[0]) || !std::isfinite(r[1])) return false;
  if (!jc) return true;
  const Eigen::Matrix<double, 2, 3> d_res_d_P = d_res.leftCols<3>();
  jc->leftCols<3>() = -d_res_d_P * Cross(Eigen::Vector3d(P[0], P[1], P[2]));
  jc->middleCols<3>(3) = -d_res_d_P * cc.R;
  int m = 6;
  if (cs.free_k) {
    jc->middleCols<4>(m) = d_res.middleCols<4>(3);
    m += 4;
  }
  for (int j = 0; j < cc.num_free_d; ++j) jc->col(m++) = d_res.col(7 + cc.free_d[j]);
  *ns = 0;
  if (s.board || data.has_orientations) {
    const Eigen::Matrix<double, 2, 3> A =
        d_res_d_P * cc.R * data.orientations[o.sample].normalized().toRotationMatrix();
    if (s.board) {
      const Eigen::Vector3d rotated = board_R * s.board_points[o.point];
      js->leftCols<3>() = -A * Cross(rotated);
      js->middleCols<3>(3) = A;
      *ns = 6;
    } else {
      js->leftCols<3>() = A;
      *ns = 3;
    }
  }
  return true;
}

std::vector<CameraCache> CacheOf(const State& s) {
  std::vector<CameraCache> cache(s.cams.size());
  for (size_t i = 0; i < s.cams.size(); ++i) {
    const CamState& cs = s.cams[i];
    CameraCache& cc = cache[i];
    cc.R = Eigen::Quaterniond(cs.q[0], cs.q[1], cs.q[2], cs.q[3]).normalized().toRotationMatrix();
    cc.jet12 = cs.free_k || cs.free_d;
    if (cs.free_d) {
      for (int j = 0; j < 5; ++j) {
        if (cs.free_dist[j]) cc.free_d[cc.num_free_d++] = j;
      }
    }
  }
  return cache;
}

}  // namespace

TangentLayout LayoutOf(const State& s, bool has_orientations) {
  TangentLayout l;
  for (const CamState& cs : s.cams) {
    l.camera_offset.push_back(l.size);
    const int n = cs.FreeCount();
    l.camera_size.push_back(n);
    l.size += n;
  }
  l.tool_offset.assign(s.tools.size(), -1);
  if (s.board) {
    l.board_offset = l.size;
    l.size += 6;
  } else if (has_orientations) {
    for (size_t p = 0; p < s.tools.size(); ++p) {
      l.tool_offset[p] = l.size;
      l.size += 3;
    }
  }
  return l;
}

NormalEquations Accumulate(const CalibrationData& data, const State& s, const TangentLayout& layout,
                           const std::vector<uint8_t>& use, const ceres::LossFunction* loss,
                           bool with_jacobian, int threads) {
  const std::vector<CameraCache> cache = CacheOf(s);
  const Eigen::Matrix3d board_R =
      s.board ? Eigen::Quaterniond(s.board_q[0], s.board_q[1], s.board_q[2], s.board_q[3])
                    .normalized()
                    .toRotationMatrix()
              : Eigen::Matrix3d::Identity();
  const int64_t n_obs = static_cast<int64_t>(data.observations.size());
  const int64_t chunks = (n_obs + kChunk - 1) / kChunk;
  const int n = layout.size;
  std::vector<NormalEquations> part(chunks);
  util::ParallelFor(chunks, threads, [&](int64_t c0, int64_t c1) {
    Eigen::Matrix<double, 2, kMaxCameraCols> jc;
    Eigen::Matrix<double, 2, kMaxSharedCols> js;
    for (int64_t c = c0; c < c1; ++c) {
      NormalEquations& ne = part[c];
      if (with_jacobian) {
        ne.H.setZero(n, n);
        ne.g.setZero(n);
      }
      const int64_t end = std::min(n_obs, (c + 1) * kChunk);
      for (int64_t k = c * kChunk; k < end; ++k) {
        if (!use[k]) continue;
        const CalibrationObservation& o = data.observations[k];
        double r[2];
        int ns = 0;
        if (!EvaluateObservation(data, s, cache, board_R, o, r, with_jacobian ? &jc : nullptr, &js,
                                 &ns)) {
          ne.finite = false;
          continue;
        }
        const double sq = r[0] * r[0] + r[1] * r[1];
        double rho[3] = {sq, 1.0, 0.0};
        if (loss) loss->Evaluate(sq, rho);
        ne.cost += 0.5 * rho[0];
        if (!with_jacobian) continue;
        const double w = rho[1];
        const int co = layout.camera_offset[o.camera], m = layout.camera_size[o.camera];
        const Eigen::Vector2d rv(r[0], r[1]);
        ne.H.block(co, co, m, m).noalias() += w * jc.leftCols(m).transpose() * jc.leftCols(m);
        ne.g.segment(co, m).noalias() += w * jc.leftCols(m).transpose() * rv;
        if (ns == 0) continue;
        const int so = s.board ? layout.board_offset : layout.tool_offset[o.point];
        const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxSharedCols,
                            kMaxCameraCols>
            cross = w * js.leftCols(ns).transpose() * jc.leftCols(m);
        ne.H.block(so, co, ns, m) += cross;
        ne.H.block(co, so, m, ns) += cross.transpose();
        ne.H.block(so, so, ns, ns).noalias() += w * js.leftCols(ns).transpose() * js.leftCols(ns);
        ne.g.segment(so, ns).noalias() += w * js.leftCols(ns).transpose() * rv;
      }
    }
  });
  NormalEquations out;
  if (with_jacobian) {
    out.H.setZero(n, n);
    out.g.setZero(n);
  }
  for (const NormalEquations& ne : part) {
    out.cost += ne.cost;
    out.finite = out.finite && ne.finite;
    if (with_jacobian) {
      out.H += ne.H;
      out.g += ne.g;
    }
  }
  out.finite = out.finite && std::isfinite(out.cost);
  return out;
}

void ApplyStep(const Eigen::VectorXd& step, const TangentLayout& layout, State* s) {
  const RotationManifoldFunctor rotation;
  auto rotate = [&](double* q, const double* delta) {
    double out[4];
    rotation.Plus(q, delta, out);
    std::copy(out, out + 4, q);
  };
  for (size_t i = 0; i < s->cams.size(); ++i) {
    CamState& cs = s->cams[i];
    const double* d = step.data() + layout.camera_offset[i];
    rotate(cs.q, d);
    for (int j = 0; j < 3; ++j) cs.c[j] += d[3 + j];
    int m = 6;
    if (cs.free_k) {
      for (int j = 0; j < 4; ++j) cs.k[j] += d[m + j];
      m += 4;
    }
    if (cs.free_d) {
      for (int j = 0; j < 5; ++j) {
        if (cs.free_dist[j]) cs.d[j] += d[m++];
      }
    }
  }
  if (s->board) {
    rotate(s->board_q, step.data() + layout.board_offset);
    for (int j = 0; j < 3; ++j) s->board_t[j] += step[layout.board_offset + 3 + j];
    s->SyncBoard();
  }
  for (size_t p = 0; p < s->tools.size() && !s->board; ++p) {
    if (layout.tool_offset[p] < 0) continue;
    for (int j = 0; j < 3; ++j) s->tools[p][j] += step[layout.tool_offset[p] + j];
  }
}

namespace {
// |x| over the free blocks' values (Ceres' parameter tolerance is relative to it).
double ParameterNorm(const State& s, const TangentLayout& layout) {
  double sq = 0;
  auto add = [&](const double* v, int n) {
    for (int j = 0; j < n; ++j) sq += v[j] * v[j];
  };
  for (const CamState& cs : s.cams) {
    add(cs.q, 4);
    add(cs.c, 3);
    if (cs.free_k) add(cs.k, 4);
    if (cs.free_d) add(cs.d, 5);
  }
  if (s.board) {
    add(s.board_q, 4);
    add(s.board_t, 3);
  }
  for (size_t p = 0; p < s.tools.size() && !s.board; ++p) {
    if (layout.tool_offset[p] >= 0) add(s.tools[p].data(), 3);
  }
  return std::sqrt(sq);
}
}  // namespace

StreamingStage SolveStreaming(const CalibrationData& data, State* s,
                              const std::vector<uint8_t>& use, Loss loss, double scale,
                              int max_iterations, int threads,
                              const std::function<void()>& on_iteration) {
  const auto t0 = std::chrono::steady_clock::now();
  // Ceres' settings of every stage (SolverOptions) and its trust-region defaults.
  const bool final_stage = loss == Loss::kNone;
  const double kFunctionTolerance = final_stage ? kFinalFunctionTolerance : 1e-12;
  const double kParameterTolerance = final_stage ? kFinalParameterTolerance : 1e-10;
  constexpr double kGradientTolerance = 1e-12, kMinRelativeDecrease = 1e-3;
  constexpr double kMinDiagonal = 1e-6, kMaxDiagonal = 1e32, kMinRadius = 1e-32;
  const std::unique_ptr<ceres::LossFunction> loss_fn(MakeLoss(loss, scale));
  const TangentLayout layout = LayoutOf(*s, data.has_orientations);
  StreamingStage out;
  NormalEquations ne = Accumulate(data, *s, layout, use, loss_fn.get(), true, threads);
  double radius = 1e4, decrease = 2.0;
  out.termination = "NO_CONVERGENCE";
  for (int it = 0; it < max_iterations && ne.finite; ++it) {
    if (ne.g.lpNorm<Eigen::Infinity>() <= kGradientTolerance) {
      out.converged = true;
      break;
    }
    const Eigen::VectorXd diag =
        ne.H.diagonal().cwiseMax(kMinDiagonal).cwiseMin(kMaxDiagonal) / radius;
    Eigen::MatrixXd A = ne.H;
    A.diagonal() += diag;
    const Eigen::LLT<Eigen::MatrixXd> llt(A);
    Eigen::VectorXd step;
    if (llt.info() == Eigen::Success) step = -llt.solve(ne.g);
    ++out.iterations;
    if (step.size() == 0 || !step.allFinite()) {
      radius /= decrease;
      decrease *= 2;
      if (radius < kMinRadius) {
        out.converged = true;
        break;
      }
      continue;
    }
    const double x_norm = ParameterNorm(*s, layout);
    if (step.norm() <= kParameterTolerance * (x_norm + kParameterTolerance)) {
      out.converged = true;
      break;
    }
    State candidate = *s;
    ApplyStep(step, layout, &candidate);
    NormalEquations next = Accumulate(data, candidate, layout, use, loss_fn.get(), true, threads);
    const double model = -(ne.g.dot(step) + 0.5 * step.dot(ne.H * step));
    const double change = ne.cost - next.cost;
    const double quality = model > 0 ? change / model : -1;
    if (next.finite && quality > kMinRelativeDecrease) {
      *s = std::move(candidate);
      const bool small = std::abs(change) <= kFunctionTolerance * ne.cost;
      ne = std::move(next);
      radius = radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * quality - 1.0, 3));
      decrease = 2.0;
      if (on_iteration) on_iteration();
      if (small) {
        out.converged = true;
        break;
      }
    } else {
      radius /= decrease;
      decrease *= 2;
      if (on_iteration) on_iteration();
      if (radius < kMinRadius) {
        out.converged = true;
        break;
      }
    }
  }
  if (out.converged) out.termination = "CONVERGENCE";
  out.cost = ne.cost;
  // The information without the loss at the final point (the plain stage's is ne.H itself).
  if (loss == Loss::kNone) out.information = std::move(ne.H);
  s->SyncBoard();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

bool CovarianceOfInformation(const Eigen::MatrixXd& information, Eigen::MatrixXd* covariance) {
  const int n = static_cast<int>(information.rows());
  if (n == 0) return false;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(information);
  if (es.info() != Eigen::Success) return false;
  const double lmax = es.eigenvalues()[n - 1], lmin = es.eigenvalues()[0];
  // Ceres' SPARSE_QR covariance refuses a reciprocal condition number (of J) below 1e-14.
  if (!(lmax > 0) || !(std::sqrt(std::max(lmin, 0.0) / lmax) > 1e-14)) return false;
  // The inverse of the Jacobi-scaled matrix (unit diagonal: its condition is that of the
  // parameters' correlations, not of their units), scaled back.
  const Eigen::VectorXd scale = information.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = scale.asDiagonal() * information * scale.asDiagonal();
  const Eigen::LLT<Eigen::MatrixXd> llt(scaled);
  if (llt.info() != Eigen::Success) return false;
  *covariance =
      scale.asDiagonal() * llt.solve(Eigen::MatrixXd::Identity(n, n)) * scale.asDiagonal();
  return covariance->allFinite();
}

}  // namespace vergence::calibration::internal
