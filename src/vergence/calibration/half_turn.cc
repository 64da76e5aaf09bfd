#include "vergence/calibration/half_turn.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <set>

#include "vergence/geometry/camera.h"
#include "vergence/util/error.h"

namespace vergence::calibration {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

double AngleDeg(const Eigen::Matrix3d& R) {
  return std::abs(Eigen::AngleAxisd(R).angle()) * kRadToDeg;
}

// The half turn about the board's z.
const Eigen::Matrix3d kHalfTurn = Eigen::Vector3d(-1, -1, 1).asDiagonal();

const geometry::Camera& RigCamera(const HalfTurnOptions& o, int camera, bool extrinsics) {
  Require(camera < static_cast<int>(o.rig->cameras.size()),
          Param("rig") + ": has " + std::to_string(o.rig->cameras.size()) +
              " cameras, the views need camera " + std::to_string(camera + 1));
  const geometry::Camera& cam = o.rig->cameras[camera];
  Require(cam.has_intrinsics && (!extrinsics || cam.has_extrinsics),
          Param("rig") + ": camera '" + cam.name + "' needs " +
              (extrinsics ? "intrinsics and extrinsics" : "intrinsics") +
              " to predict the board's orientation");
  return cam;
}

HalfTurnResult Predict(const board::Board& b, const io::MotionLog& poses,
                       const std::vector<HalfTurnView>& views, const HalfTurnOptions& o,
                       const std::vector<int>& partner) {
  HalfTurnResult out;
  out.method = "prediction";
  for (const HalfTurnView& v : views) {
    const geometry::Camera& cam = RigCamera(o, v.camera, true);
    const io::MotionSample& s = poses.samples[v.sample];
    double err[2] = {0, 0};
    int n = 0;
    for (size_t k = 0; k < v.ids.size(); ++k) {
      const int j = b.PointIndex(v.ids[k]);
      const int js[2] = {j, partner[j]};
      std::optional<Eigen::Vector2d> uv[2];
      for (int t = 0; t < 2; ++t) {
        uv[t] = geometry::ProjectPixel(
            cam, s.position + s.orientation * (*o.board_in_tool * b.points[js[t]].position));
      }
      if (!uv[0] || !uv[1]) continue;
      for (int t = 0; t < 2; ++t) err[t] += (v.pixels[k] - *uv[t]).norm();
      ++n;
    }
    HalfTurnDecision d;
    if (n > 0 && err[0] < 0.5 * err[1]) {
      d.turned = false;
    } else if (n > 0 && err[1] < 0.5 * err[0]) {
      d.turned = true;
    } else {
      d.rejected = "half-turn order unresolved: the predicted board fits both orders (" +
                   std::to_string(n > 0 ? err[0] / n : NAN) + " px, " +
                   std::to_string(n > 0 ? err[1] / n : NAN) + " px)";
    }
    out.views.push_back(d);
  }
  return out;
}

// The detector-order rotation cam_from_board of every view by PnP; false where it fails.
std::vector<std::optional<Eigen::Matrix3d>> BoardRotations(const board::Board& b,
                                                           const std::vector<HalfTurnView>& views,
                                                           const HalfTurnOptions& o) {
  std::vector<std::optional<Eigen::Matrix3d>> out(views.size());
  std::map<int, std::vector<size_t>> of_camera;
  for (size_t v = 0; v < views.size(); ++v) of_camera[views[v].camera].push_back(v);
  auto object = [&](const HalfTurnView& v) {
    std::vector<cv::Point3f> p;
    for (int id : v.ids) {
      const Eigen::Vector3d& q = b.points[b.PointIndex(id)].position;
      p.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()), 0.0f);
    }
    return p;
  };
  auto image = [](const HalfTurnView& v) {
    std::vector<cv::Point2f> p;
    for (const Eigen::Vector2d& q : v.pixels)
      p.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
    return p;
  };
  for (const auto& [camera, list] : of_camera) {
    cv::Mat K, dist;
    if (o.rig) {
      const geometry::Camera& cam = RigCamera(o, camera, false);
      cv::Mat(3, 3, CV_64F, const_cast<double*>(Eigen::Matrix3d(cam.K.transpose()).data()))
          .copyTo(K);
      dist = cv::Mat(cam.distortion, true);
    } else {
      // The camera calibrated from its views (each with its own pose, which absorbs a half
      // turn): the focal length and k1; the principal point at the image's centre.
      std::vector<std::vector<cv::Point3f>> objects;
      std::vector<std::vector<cv::Point2f>> images;
      for (size_t v : list) {
        objects.push_back(object(views[v]));
        images.push_back(image(views[v]));
      }
      const HalfTurnView& first = views[list.front()];
      std::vector<cv::Mat> rvecs, tvecs;
      try {
        K = cv::initCameraMatrix2D(objects, images, cv::Size(first.width, first.height), 1.0);
        K.at<double>(0, 2) = (first.width - 1) / 2.0;
        K.at<double>(1, 2) = (first.height - 1) / 2.0;
        cv::calibrateCamera(objects, images, cv::Size(first.width, first.height), K, dist, rvecs,
                            tvecs,
                            cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_PRINCIPAL_POINT |
                                cv::CALIB_FIX_ASPECT_RATIO | cv::CALIB_ZERO_TANGENT_DIST |
                                cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3);
      } catch (const cv::Exception&) {
        continue;
      }
      if (!(K.at<double>(0, 0) > 0) || !std::isfinite(K.at<double>(0, 0))) continue;
    }
    for (size_t v : list) {
      cv::Mat rvec, tvec;
      bool ok = false;
      try {
        ok = cv::solvePnP(object(views[v]), image(views[v]), K, dist, rvec, tvec, false,
                          cv::SOLVEPNP_IPPE);
      } catch (const cv::Exception&) {
        ok = false;
      }
      if (!ok) continue;
      cv::Mat R;
      cv::Rodrigues(rvec, R);
      Eigen::Matrix3d A;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) A(r, c) = R.at<double>(r, c);
      out[v] = A;
    }
  }
  return out;
}

// Which of two angle errors (degrees) clearly holds: +1 the first (under `tol` with the other
// over twice that), -1 the second, 0 neither.
int Clearer(double first, double second, double tol) {
  if (first < tol && second > 2 * tol) return 1;
  if (second < tol && first > 2 * tol) return -1;
  return 0;
}

// The relation of two views' orders from their board rotations and the tool's relative
// rotation: +1 alike, -1 one turned, 0 unknown. `turn_b`: view b's rotation is turned.
int Relation(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B, double tool_angle_deg,
             double tol_deg) {
  return Clearer(std::abs(AngleDeg(A * B.transpose()) - tool_angle_deg),
                 std::abs(AngleDeg(A * kHalfTurn * B.transpose()) - tool_angle_deg), tol_deg);
}

HalfTurnResult Consistency(const io::MotionLog& poses, const std::vector<HalfTurnView>& views,
                           const HalfTurnOptions& o,
                           const std::vector<std::optional<Eigen::Matrix3d>>& A) {
  HalfTurnResult out;
  out.method = "consistency";
  out.views.resize(views.size());
  const double tol = o.max_angle_error_deg;
  std::vector<int> turn(views.size(), -1);  // -1: undecided
  auto Q = [&](size_t v) { return poses.samples[views[v].sample].orientation.toRotationMatrix(); };
  std::map<int, std::vector<size_t>> of_camera;
  for (size_t v = 0; v < views.size(); ++v) {
    if (A[v]) {
      of_camera[views[v].camera].push_back(v);
    } else {
      out.views[v].rejected = "half-turn order unresolved: no board pose from the points (PnP)";
    }
  }
  // Within each camera: the relations of every pair, the numbering along them from the view
  // with the most, and the check of every view against all of its relations.
  for (auto& [camera, list] : of_camera) {
    const size_t n = list.size();
    std::vector<std::vector<int>> rel(n, std::vector<int>(n, 0));
    std::vector<int> degree(n, 0);
    for (size_t a = 0; a < n; ++a) {
      for (size_t c = a + 1; c < n; ++c) {
        const double q = AngleDeg(Q(list[a]) * Q(list[c]).transpose());
        rel[a][c] = rel[c][a] = Relation(*A[list[a]], *A[list[c]], q, tol);
        degree[a] += rel[a][c] != 0, degree[c] += rel[a][c] != 0;
      }
    }
    const size_t root = std::max_element(degree.begin(), degree.end()) - degree.begin();
    std::vector<int> t(n, -1);
    t[root] = 0;
    std::vector<size_t> queue = {root};
    for (size_t i = 0; i < queue.size(); ++i) {
      const size_t a = queue[i];
      for (size_t c = 0; c < n; ++c) {
        if (t[c] >= 0 || rel[a][c] == 0) continue;
        t[c] = rel[a][c] > 0 ? t[a] : 1 - t[a];
        queue.push_back(c);
      }
    }
    for (size_t a = 0; a < n; ++a) {
      if (t[a] < 0) {
        out.views[list[a]].rejected =
            "half-turn order unresolved: no other view of the camera relates its order";
        continue;
      }
      int agree = 0, disagree = 0;
      for (size_t c = 0; c < n; ++c) {
        if (t[c] < 0 || rel[a][c] == 0) continue;
        ((rel[a][c] > 0) == (t[a] == t[c]) ? agree : disagree) += 1;
      }
      if (agree + disagree == 0) {
        out.views[list[a]].rejected =
            "half-turn order unresolved: no other view of the camera relates its order";
        continue;
      }
      if (disagree >= agree) {
        out.views[list[a]].rejected =
            "half-turn order unresolved: the other views disagree on its order (" +
            std::to_string(disagree) + " of " + std::to_string(agree + disagree) + ")";
        continue;
      }
      turn[list[a]] = t[a];
    }
  }
  // Between cameras: the camera with the most numbered views is the reference.
  std::map<int, std::map<int, size_t>> by_camera_sample;  // camera -> sample -> view
  for (size_t v = 0; v < views.size(); ++v) {
    if (turn[v] >= 0) by_camera_sample[views[v].camera][views[v].sample] = v;
  }
  int ref = -1;
  for (const auto& [camera, m] : by_camera_sample) {
    if (ref < 0 || m.size() > by_camera_sample[ref].size()) ref = camera;
  }
  auto turned_rotation = [&](size_t v, int extra) {
    return ((turn[v] ^ extra) ? Eigen::Matrix3d(*A[v] * kHalfTurn) : *A[v]);
  };
  for (auto& [camera, m] : by_camera_sample) {
    if (camera == ref) continue;
    std::vector<std::pair<size_t, size_t>> common;  // (reference view, this camera's view)
    for (const auto& [sample, v] : m) {
      const auto it = by_camera_sample[ref].find(sample);
      if (it != by_camera_sample[ref].end()) common.push_back({it->second, v});
    }
    int votes[2] = {0, 0};
    for (size_t a = 0; a < common.size(); ++a) {
      for (size_t c = a + 1; c < common.size(); ++c) {
        double spread[2];  // the change of the rotation between the cameras, degrees
        for (int g = 0; g < 2; ++g) {
          const Eigen::Matrix3d Ma = turned_rotation(common[a].first, 0) *
                                     turned_rotation(common[a].second, g).transpose();
          const Eigen::Matrix3d Mc = turned_rotation(common[c].first, 0) *
                                     turned_rotation(common[c].second, g).transpose();
          spread[g] = AngleDeg(Ma * Mc.transpose());
        }
        const int clearer = Clearer(spread[0], spread[1], tol);
        if (clearer != 0) ++votes[clearer > 0 ? 0 : 1];
      }
    }
    if (votes[0] == votes[1]) {
      for (const auto& [sample, v] : m) {
        turn[v] = -1;
        out.views[v].rejected =
            "half-turn order unresolved: no two poses seen by this camera and "
            "camera " +
            std::to_string(ref + 1) + " relate their orders";
      }
      continue;
    }
    if (votes[1] > votes[0]) {
      for (const auto& [sample, v] : m) turn[v] ^= 1;
    }
  }
  // The detector's end first for most views.
  int turned = 0, kept = 0;
  for (int t : turn) turned += t == 1, kept += t == 0;
  for (size_t v = 0; v < views.size(); ++v) {
    if (turn[v] >= 0) out.views[v].turned = (turn[v] == 1) != (turned > kept);
  }
  return out;
}

}  // namespace

std::vector<int> HalfTurnPartners(const board::Board& b) {
  std::vector<int> out(b.points.size(), -1);
  const Eigen::Vector3d centre(b.width / 2, b.height / 2, 0);
  for (size_t i = 0; i < b.points.size(); ++i) {
    const Eigen::Vector3d turned = 2 * centre - b.points[i].position;
    for (size_t j = 0; j < b.points.size(); ++j) {
      if ((b.points[j].position - Eigen::Vector3d(turned.x(), turned.y(), 0)).norm() <
          1e-6 * b.square) {
        out[i] = static_cast<int>(j);
      }
    }
    Require(out[i] >= 0, "the board's points do not map onto themselves under a half turn (" +
                             board::Describe(b) + ")");
  }
  return out;
}

HalfTurnResult ResolveHalfTurns(const board::Board& board, const io::MotionLog& poses,
                                const std::vector<HalfTurnView>& views,
                                const HalfTurnOptions& options) {
  const std::vector<int> partner = HalfTurnPartners(board);
  for (const HalfTurnView& v : views) {
    VERGENCE_CHECK(v.sample >= 0 && v.sample < static_cast<int>(poses.samples.size()),
                   "view of a sample the poses do not have");
    VERGENCE_CHECK(v.ids.size() == v.pixels.size(), "ids and pixels differ in number");
  }
  HalfTurnResult out;
  if (options.rig && options.board_in_tool) {
    out = Predict(board, poses, views, options, partner);
  } else if (!poses.has_orientations) {
    out.method = "consistency";
    out.views.assign(views.size(), {false,
                                    "half-turn order unresolved: the poses have no tool "
                                    "orientations"});
  } else {
    out = Consistency(poses, views, options, BoardRotations(board, views, options));
  }
  for (const HalfTurnDecision& d : out.views) {
    out.turned += d.rejected.empty() && d.turned;
    out.dropped += !d.rejected.empty();
  }
  return out;
}

std::optional<Eigen::Isometry3d> ReadBoardInTool(const nlohmann::json& doc,
                                                 const std::string& source) {
  if (!doc.is_object() || !doc.contains("board_in_tool")) return std::nullopt;
  const nlohmann::json& j = doc["board_in_tool"];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  try {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) T.linear()(r, c) = j.at("R").at(r).at(c).get<double>();
      T.translation()[r] = j.at("t").at(r).get<double>();
    }
  } catch (const nlohmann::json::exception&) {
    throw InputError(Where(source, 0, "board_in_tool") +
                     "expected {\"R\": 3 rows of 3 numbers, \"t\": 3 numbers (m)}");
  }
  Require(T.matrix().allFinite() &&
              (T.linear() * T.linear().transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
              T.linear().determinant() > 0,
          Where(source, 0, "board_in_tool.R") + "expected a rotation matrix");
  return T;
}

}  // namespace vergence::calibration
