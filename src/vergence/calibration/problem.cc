#include "vergence/calibration/problem.h"

#include <algorithm>

#include "vergence/calibration/reprojection_error.h"
#include "vergence/calibration/time_offset.h"
#include "vergence/calibration/trajectory.h"
#include "vergence/util/error.h"

namespace vergence::calibration::internal {

std::array<double, 8> CamState::Dist8() const {
  return {d[0], d[1], d[2], d[3], d[4], k456[0], k456[1], k456[2]};
}

Eigen::Matrix3d CamState::K() const {
  Eigen::Matrix3d m;
  m << k[0], skew, k[2], 0, k[1], k[3], 0, 0, 1;
  return m;
}

void CamState::SetIntrinsics(const geometry::Camera& cam) {
  k[0] = cam.K(0, 0);
  k[1] = cam.K(1, 1);
  k[2] = cam.K(0, 2);
  k[3] = cam.K(1, 2);
  skew = cam.K(0, 1);
  for (int i = 0; i < 5; ++i)
    d[i] = i < static_cast<int>(cam.distortion.size()) ? cam.distortion[i] : 0.0;
  for (int i = 0; i < 3; ++i) {
    k456[i] = 5 + i < static_cast<int>(cam.distortion.size()) ? cam.distortion[5 + i] : 0.0;
  }
  width = cam.width;
  height = cam.height;
}

void CamState::SetPose(const Eigen::Matrix3d& R, const Eigen::Vector3d& centre) {
  const Eigen::Quaterniond qq(R);
  q[0] = qq.w();
  q[1] = qq.x();
  q[2] = qq.y();
  q[3] = qq.z();
  for (int i = 0; i < 3; ++i) c[i] = centre[i];
}

geometry::Camera CamState::ToCamera() const {
  geometry::Camera cam;
  cam.name = name;
  cam.K = K();
  cam.width = width;
  cam.height = height;
  const std::array<double, 8> d8 = Dist8();
  const bool rational = k456[0] != 0 || k456[1] != 0 || k456[2] != 0;
  cam.distortion.assign(d8.begin(), d8.begin() + (rational ? 8 : 5));
  bool zero = true;
  for (double v : cam.distortion) zero = zero && v == 0;
  if (zero) cam.distortion.clear();
  cam.R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  cam.c = Eigen::Vector3d(c[0], c[1], c[2]);
  cam.has_intrinsics = cam.has_extrinsics = true;
  return cam;
}

int CamState::FreeCount() const {
  int n = 6 + (free_k ? 4 : 0);
  if (free_d) n += static_cast<int>(std::count(free_dist.begin(), free_dist.end(), true));
  return n;
}

void State::SyncBoard() {
  if (!board) return;
  const Eigen::Quaterniond q(board_q[0], board_q[1], board_q[2], board_q[3]);
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  tools.resize(board_points.size());
  for (size_t j = 0; j < board_points.size(); ++j) {
    const Eigen::Vector3d p =
        R * board_points[j] + Eigen::Vector3d(board_t[0], board_t[1], board_t[2]);
    tools[j] = {p.x(), p.y(), p.z()};
  }
}

void State::SetBoardPose(const Eigen::Quaterniond& tool_from_board, const Eigen::Vector3d& t) {
  const Eigen::Quaterniond q = tool_from_board.normalized();
  board_q[0] = q.w();
  board_q[1] = q.x();
  board_q[2] = q.y();
  board_q[3] = q.z();
  for (int j = 0; j < 3; ++j) board_t[j] = t[j];
  SyncBoard();
}

namespace {
// "0..23" or "0..3, 8..11": the ids, ascending, as ranges.
std::string IdRanges(const board::Board& board) {
  std::string out;
  size_t j = 0;
  const std::vector<board::BoardPoint>& p = board.points;
  while (j < p.size()) {
    size_t e = j;
    while (e + 1 < p.size() && p[e + 1].id == p[e].id + 1) ++e;
    if (!out.empty()) out += ", ";
    out += std::to_string(p[j].id);
    if (e > j) out += ".." + std::to_string(p[e].id);
    j = e + 1;
  }
  return out;
}
}  // namespace

void SetBoardObservations(const board::Board& board,
                          const std::vector<io::PointObservation>& observations,
                          const std::string& observations_source, const std::string& board_source,
                          CalibrationData* d) {
  d->observations.clear();
  d->board_points.clear();
  d->num_points = static_cast<int>(board.points.size());
  for (const board::BoardPoint& p : board.points) d->board_points.push_back(p.position);
  for (const io::PointObservation& o : observations) {
    const int j = board.PointIndex(o.point);
    Require(j >= 0,
            "point_id " + std::to_string(o.point) + " is not a point of the board '" +
                board_source + "' (its " + std::to_string(board.points.size()) + " point ids are " +
                IdRanges(board) + "): the observations were tracked with another board file",
            observations_source, o.line, "point_id");
    d->observations.push_back({o.sample, o.camera, j, o.uv});
  }
  d->source = observations_source;
}

void CheckBoardViews(const CalibrationData& data, const std::vector<CamState>& cams, Refine refine,
                     const std::string& src) {
  std::vector<std::vector<int>> poses(cams.size());
  for (const CalibrationObservation& o : data.observations) {
    if (o.camera >= 0 && o.camera < static_cast<int>(cams.size()))
      poses[o.camera].push_back(o.sample);
  }
  for (size_t i = 0; i < cams.size(); ++i) {
    const CamState& cs = cams[i];
    if (!cs.free_k && !cs.free_d) continue;
    std::vector<int>& p = poses[i];
    std::sort(p.begin(), p.end());
    const int n = static_cast<int>(std::unique(p.begin(), p.end()) - p.begin());
    Require(n >= kMinBoardPosesForIntrinsics,
            "camera '" + cs.name + "' sees the board in only " + std::to_string(n) + " pose" +
                (n == 1 ? "" : "s") + ", too few to pin down the intrinsics that " +
                Param("refine") + " " + ToString(refine) + " frees (at least " +
                std::to_string(kMinBoardPosesForIntrinsics) +
                " views of the board at different orientations are needed): record more poses "
                "with the board tilted by 20° or more toward this camera, or give " +
                Param("init") + " with the camera's intrinsics and refine none",
            src);
  }
}

State StateOfSummary(const CalibrateSummary& summary) {
  State s;
  const auto named = [&](const std::string& name) {
    return std::find(summary.parameter_names.begin(), summary.parameter_names.end(), name) !=
           summary.parameter_names.end();
  };
  for (const geometry::Camera& cam : summary.rig.cameras) {
    CamState cs;
    cs.name = cam.name;
    cs.SetIntrinsics(cam);
    cs.SetPose(cam.R, cam.c);
    cs.free_k = named(cam.name + ".fx");
    const char* dist[5] = {"k1", "k2", "p1", "p2", "k3"};
    for (int j = 0; j < 5; ++j) {
      cs.free_dist[j] = named(cam.name + "." + dist[j]);
      cs.free_d = cs.free_d || cs.free_dist[j];
    }
    s.cams.push_back(cs);
  }
  if (summary.time_offset.mode == TimeOffsetMode::kEstimate) {
    s.time_offset_free = true;
    s.time_offset[0] = summary.time_offset.seconds;
    s.max_time_offset = summary.max_time_offset_s;
  }
  if (summary.has_board) {
    s.board = true;
    s.board_points = summary.board_points;
    s.SetBoardPose(summary.board_rotation, summary.board_translation);
    return s;
  }
  for (const Eigen::Vector3d& p : summary.tool_points) s.tools.push_back({p.x(), p.y(), p.z()});
  if (s.tools.empty()) s.tools.push_back({0.0, 0.0, 0.0});
  return s;
}

Eigen::Vector3d TrackedPointOf(const CalibrationData& data, const State& s,
                               const CalibrationObservation& o) {
  const bool timed = s.time_offset_free && data.trajectory;
  const double t = timed ? data.sample_times[o.sample] + s.time_offset[0] : 0.0;
  const Eigen::Vector3d x = timed ? data.trajectory->PositionAt(t) : data.positions[o.sample];
  if (!data.has_orientations) return x;
  const std::array<double, 3>& p = s.tools[o.point];
  const Eigen::Quaterniond q =
      timed ? data.trajectory->OrientationAt(t) : data.orientations[o.sample];
  return x + q * Eigen::Vector3d(p[0], p[1], p[2]);
}

ObservationCost MakeObservationCost(const CalibrationData& data, State* s,
                                    const CalibrationObservation& o) {
  CamState& cs = s->cams[o.camera];
  const Eigen::Quaterniond tool =
      data.has_orientations ? data.orientations[o.sample] : Eigen::Quaterniond::Identity();
  double* tool_block = s->tools[o.point].data();
  if (s->board) {
    return {BoardReprojectionError::Create(o.uv, data.positions[o.sample], tool, cs.skew, cs.k456,
                                           s->board_points[o.point]),
            {cs.q, cs.c, cs.k, cs.d, s->board_q, s->board_t}};
  }
  if (s->time_offset_free && data.trajectory) {
    return {TimedReprojectionError::Create(o.uv, data.trajectory.get(), data.sample_times[o.sample],
                                           data.has_orientations, cs.skew, cs.k456),
            {cs.q, cs.c, cs.k, cs.d, tool_block, s->time_offset}};
  }
  if (cs.free_k || cs.free_d) {
    return {FullReprojectionError::Create(o.uv, data.positions[o.sample], tool, cs.skew, cs.k456),
            {cs.q, cs.c, cs.k, cs.d, tool_block}};
  }
  return {
      new PoseReprojectionErrorAnalytic(o.uv, data.positions[o.sample], tool, cs.K(), cs.Dist8()),
      {cs.q, cs.c, tool_block}};
}

Eigen::Vector2d Residual(const CalibrationData& data, const State& s,
                         const CalibrationObservation& o) {
  const CamState& cs = s.cams[o.camera];
  const Eigen::Vector3d r = TrackedPointOf(data, s, o);
  const std::array<double, 8> d8 = cs.Dist8();
  double uv[2];
  ProjectToPixel<double>(cs.q, cs.c, cs.k[0], cs.k[1], cs.k[2], cs.k[3], cs.skew, d8.data(),
                         r.data(), uv);
  return Eigen::Vector2d(uv[0], uv[1]) - o.uv;
}

std::vector<double> ResidualNorms(const CalibrationData& data, const State& s) {
  std::vector<double> r(data.observations.size());
  for (size_t k = 0; k < r.size(); ++k) r[k] = Residual(data, s, data.observations[k]).norm();
  return r;
}

ceres::LossFunction* MakeLoss(Loss loss, double scale) {
  switch (loss) {
    case Loss::kCauchy:
      return new ceres::CauchyLoss(scale);
    case Loss::kHuber:
      return new ceres::HuberLoss(scale);
    case Loss::kNone:
      return nullptr;
  }
  return nullptr;
}

std::unique_ptr<ceres::Problem> BuildProblem(const CalibrationData& data, State* s,
                                             const std::vector<double>& weight, Loss loss,
                                             double scale) {
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  auto problem_ptr = std::make_unique<ceres::Problem>(po);
  ceres::Problem& problem = *problem_ptr;
  ceres::LossFunction* loss_fn = MakeLoss(loss, scale);
  bool loss_used = false;
  for (size_t k = 0; k < data.observations.size(); ++k) {
    if (!(weight[k] > 0)) continue;
    const ObservationCost oc = MakeObservationCost(data, s, data.observations[k]);
    // A weight other than 1 (bootstrap multiplicities, plain least squares only) scales the
    // squared residual; each block then owns its ScaledLoss.
    ceres::LossFunction* block_loss = loss_fn;
    if (weight[k] != 1.0) {
      block_loss = new ceres::ScaledLoss(nullptr, weight[k], ceres::DO_NOT_TAKE_OWNERSHIP);
    } else {
      loss_used = true;
    }
    problem.AddResidualBlock(oc.cost, block_loss, oc.blocks);
  }
  // A loss no block took is not owned by the problem.
  if (!loss_used) delete loss_fn;
  for (CamState& cs : s->cams) {
    if (!problem.HasParameterBlock(cs.q)) continue;
    problem.SetManifold(cs.q, new RotationManifold);
    if (cs.free_k || cs.free_d || s->board || s->time_offset_free) {
      if (!cs.free_k) problem.SetParameterBlockConstant(cs.k);
      if (!cs.free_d) {
        problem.SetParameterBlockConstant(cs.d);
      } else {
        std::vector<int> fixed;
        for (int j = 0; j < 5; ++j) {
          if (!cs.free_dist[j]) fixed.push_back(j);
        }
        if (fixed.size() == 5) {
          problem.SetParameterBlockConstant(cs.d);
        } else if (!fixed.empty()) {
          problem.SetManifold(cs.d, new ceres::SubsetManifold(5, fixed));
        }
      }
    }
  }
  if (s->board && problem.HasParameterBlock(s->board_q)) {
    problem.SetManifold(s->board_q, new RotationManifold);
  }
  if (s->time_offset_free && problem.HasParameterBlock(s->time_offset)) {
    problem.SetParameterLowerBound(s->time_offset, 0, -s->max_time_offset);
    problem.SetParameterUpperBound(s->time_offset, 0, s->max_time_offset);
  }
  if (!data.has_orientations && !s->board) {
    for (auto& t : s->tools) {
      if (problem.HasParameterBlock(t.data())) problem.SetParameterBlockConstant(t.data());
    }
  }
  return problem_ptr;
}

ceres::Solver::Options SolverOptions(int max_iterations, int threads) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-10;
  so.num_threads = threads;
  so.logging_type = ceres::SILENT;
  return so;
}

std::vector<double*> FreeBlocks(State* s, bool has_orientations) {
  std::vector<double*> blocks;
  for (CamState& cs : s->cams) {
    blocks.push_back(cs.q);
    blocks.push_back(cs.c);
    if (cs.free_k) blocks.push_back(cs.k);
    if (cs.free_d) blocks.push_back(cs.d);
  }
  if (s->board) {
    blocks.push_back(s->board_q);
    blocks.push_back(s->board_t);
  } else if (has_orientations) {
    for (auto& t : s->tools) blocks.push_back(t.data());
  }
  if (s->time_offset_free) blocks.push_back(s->time_offset);
  return blocks;
}

std::optional<ceres::CRSMatrix> FreeBlockJacobian(ceres::Problem* problem, State* s,
                                                  bool has_orientations, bool require_all_blocks) {
  ceres::Problem::EvaluateOptions eo;
  for (double* b : FreeBlocks(s, has_orientations)) {
    if (problem->HasParameterBlock(b)) {
      eo.parameter_blocks.push_back(b);
    } else if (require_all_blocks) {
      return std::nullopt;
    }
  }
  eo.apply_loss_function = false;
  ceres::CRSMatrix crs;
  if (!problem->Evaluate(eo, nullptr, nullptr, nullptr, &crs)) return std::nullopt;
  return crs;
}

}  // namespace vergence::calibration::internal
