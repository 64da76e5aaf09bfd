#include "vergence/stability/probability.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <random>

#include "vergence/util/error.h"

namespace vergence::stability {

RigCovariance CovarianceFromJson(const nlohmann::json& doc, const std::string& source) {
  Require(doc.is_object() && doc.contains("covariance"),
          "no \"covariance\" (expected a rig written by vergence calibrate)", source, 0,
          "covariance");
  const nlohmann::json& c = doc["covariance"];
  Require(c.is_object() && c.contains("parameters") && c["parameters"].is_array(),
          "expected \"parameters\": [names...]", source, 0, "covariance.parameters");
  Require(c.contains("matrix") && c["matrix"].is_array(), "expected \"matrix\": [[...], ...]",
          source, 0, "covariance.matrix");
  RigCovariance out;
  for (const auto& p : c["parameters"]) {
    Require(p.is_string(), "expected parameter names (strings)", source, 0,
            "covariance.parameters");
    out.parameters.push_back(p.get<std::string>());
  }
  const int n = static_cast<int>(out.parameters.size());
  const nlohmann::json& m = c["matrix"];
  Require(static_cast<int>(m.size()) == n,
          "expected " + std::to_string(n) + " rows (one per parameter)", source, 0,
          "covariance.matrix");
  out.matrix.resize(n, n);
  for (int i = 0; i < n; ++i) {
    const std::string f = "covariance.matrix[" + std::to_string(i) + "]";
    Require(m[i].is_array() && static_cast<int>(m[i].size()) == n,
            "expected a row of " + std::to_string(n) + " numbers", source, 0, f);
    for (int j = 0; j < n; ++j) {
      Require(m[i][j].is_number() && std::isfinite(m[i][j].get<double>()),
              "expected a finite number", source, 0, f + "[" + std::to_string(j) + "]");
      out.matrix(i, j) = m[i][j].get<double>();
    }
  }
  Require(out.matrix.isApprox(out.matrix.transpose(), 1e-6) || out.matrix.norm() == 0,
          "the covariance matrix must be symmetric", source, 0, "covariance.matrix");
  return out;
}

geometry::Rig ApplyCovarianceDelta(const geometry::Rig& est, const RigCovariance& cov,
                                   const Eigen::VectorXd& delta) {
  geometry::Rig out = est;
  std::vector<Eigen::Vector3d> rot(out.cameras.size(), Eigen::Vector3d::Zero());
  for (size_t k = 0; k < cov.parameters.size(); ++k) {
    const std::string& name = cov.parameters[k];
    const auto dot = name.rfind('.');
    if (dot == std::string::npos) continue;
    const int idx = geometry::FindCamera(out, name.substr(0, dot));
    if (idx < 0) continue;  // e.g. the tool point
    const std::string p = name.substr(dot + 1);
    geometry::Camera& cam = out.cameras[idx];
    const double v = delta(static_cast<int>(k));
    if (p == "rx")
      rot[idx].x() += v;
    else if (p == "ry")
      rot[idx].y() += v;
    else if (p == "rz")
      rot[idx].z() += v;
    else if (p == "cx")
      cam.c.x() += v;
    else if (p == "cy")
      cam.c.y() += v;
    else if (p == "cz")
      cam.c.z() += v;
    else if (p == "fx")
      cam.K(0, 0) += v;
    else if (p == "fy")
      cam.K(1, 1) += v;
    else if (p == "u0")
      cam.K(0, 2) += v;
    else if (p == "v0")
      cam.K(1, 2) += v;
    // distortion coefficients: marginalised (the analysis assumes compensated distortion)
  }
  for (size_t i = 0; i < out.cameras.size(); ++i) {
    const double angle = rot[i].norm();
    if (angle > 0) {
      out.cameras[i].R =
          Eigen::AngleAxisd(angle, rot[i] / angle).toRotationMatrix() * out.cameras[i].R;
    }
  }
  return out;
}

void ProbabilityOptions::Check() const {
  Require(samples >= 1 && samples <= 1000000, "--samples: must be in 1..1000000");
  Require(threads >= 0, "--threads: must be >= 0");
}

ProbabilityMap StabilityProbability(const MapProblem& problem, const RigCovariance& cov,
                                    const ProbabilityOptions& o, const SampledOptions* sampled) {
  o.Check();
  Require(!problem.planar, "a probability map needs a stereo rig with a covariance");
  const auto start = std::chrono::steady_clock::now();
  // Σ = V Λ Vᵀ, draws V sqrt(max(Λ, 0)) z.
  const Eigen::MatrixXd sym = 0.5 * (cov.matrix + cov.matrix.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(sym);
  const Eigen::MatrixXd L =
      es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  MapProblem p = problem;
  MapOptions mo;
  mo.threads = o.threads;
  mo.eigenvalues = sampled != nullptr;
  const int64_t n = static_cast<int64_t>(p.x.n) * p.y.n * p.z.n;
  ProbabilityMap out;
  out.samples = o.samples;
  out.p_stable.assign(n, 0.0);
  if (sampled) out.p_disc_stable.assign(n, 0.0);
  Eigen::VectorXd z(sym.rows());
  for (int s = 0; s < o.samples; ++s) {
    for (int k = 0; k < z.size(); ++k) z(k) = normal(rng);
    p.truth = ApplyCovarianceDelta(problem.estimate, cov, L * z);
    StabilityMap m = ComputeMap(p, mo);
    for (int64_t i = 0; i < n; ++i) out.p_stable[i] += m.stable[i];
    if (sampled) {
      ApplySampledModel(&m, *sampled, o.threads);
      for (int64_t i = 0; i < n; ++i) out.p_disc_stable[i] += m.disc_stable[i];
    }
  }
  for (int64_t i = 0; i < n; ++i) {
    out.p_stable[i] /= o.samples;
    const double q = out.p_stable[i];
    out.max_standard_error = std::max(out.max_standard_error, std::sqrt(q * (1 - q) / o.samples));
    if (sampled) {
      const double r = out.p_disc_stable[i] /= o.samples;
      out.max_standard_error = std::max(out.max_standard_error, std::sqrt(r * (1 - r) / o.samples));
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace vergence::stability
