#include "vergence/io/covariance_json.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "vergence/io/json_text.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"

namespace vergence::io {

geometry::RigCovariance CovarianceFromJson(const nlohmann::json& doc, const std::string& source,
                                           const geometry::Rig* rig) {
  Require(doc.is_object() && doc.contains("covariance"),
          "no \"covariance\" (expected a rig written by vergence calibrate)", source, 0,
          "covariance");
  const nlohmann::json& c = doc["covariance"];
  Require(c.is_object() && c.contains("parameters") && c["parameters"].is_array(),
          "expected \"parameters\": [names...]", source, 0, "covariance.parameters");
  Require(c.contains("matrix") && c["matrix"].is_array(), "expected \"matrix\": [[...], ...]",
          source, 0, "covariance.matrix");
  geometry::RigCovariance out;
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
  if (n > 0) {
    // Draws take V sqrt(max(Λ, 0)) z: a negative eigenvalue would be clipped silently.
    const Eigen::VectorXd eig =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (out.matrix + out.matrix.transpose()),
                                                       Eigen::EigenvaluesOnly)
            .eigenvalues();
    const double largest = eig.cwiseAbs().maxCoeff();
    Require(eig.minCoeff() >= -1e-9 * largest,
            "the covariance matrix must be positive semi-definite (smallest eigenvalue " +
                std::to_string(eig.minCoeff()) + ", largest " + std::to_string(eig.maxCoeff()) +
                ")",
            source, 0, "covariance.matrix");
  }
  if (rig) {
    for (int i = 0; i < n; ++i) {
      const std::string& name = out.parameters[i];
      const size_t dot = name.rfind('.');
      if (dot == std::string::npos || !geometry::FindParameter(name.substr(dot + 1))) continue;
      // calibrate's tracked points: "tool.x", "tool2.y", ... (docs/formats.md).
      const std::string owner = name.substr(0, dot);
      if (owner.rfind("tool", 0) == 0 &&
          owner.find_first_not_of("0123456789", 4) == std::string::npos) {
        continue;
      }
      Require(geometry::FindCamera(*rig, owner) >= 0, "'" + name + "' names no camera of the rig",
              source, 0, "covariance.parameters[" + std::to_string(i) + "]");
    }
  }
  return out;
}

geometry::RigCovariance ReadCovariance(const std::string& path, const geometry::Rig* rig) {
  const std::string text = ReadFile(path);
  size_t b = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  b = text.find_first_not_of(" \t\r\n", b);
  Require(b != std::string::npos && text[b] == '{',
          "not a vergence.rig/1 document: a covariance comes from the rig JSON that vergence "
          "calibrate writes (other tools' rig formats hold none; calibrate writing another "
          "format writes it to STEM.vergence.json beside the output)",
          path);
  return CovarianceFromJson(ParseJson(text, path), path, rig);
}

}  // namespace vergence::io
