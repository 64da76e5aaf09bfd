#include "vergence/calibration/simulate.h"

#include <cmath>
#include <numbers>
#include <random>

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

}  // namespace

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
