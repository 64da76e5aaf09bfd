// Fuzz target: the covariance document (io::CovarianceFromJson). The library reads it but
// only calibrate (with Ceres) writes it, so the round trip writes the object back in the
// documented form {"covariance": {"parameters": [...], "matrix": [[...]]}} here, dumps,
// parses and reads it again: the same names and exactly the same matrix. Invariants: a
// square matrix, one row per name, finite, symmetric to the reader's tolerance.
#include "fuzz_common.h"
#include "vergence/io/covariance_json.h"
#include "vergence/io/json_text.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = vergence::fuzz::Text(data, size);
  vergence::fuzz::RunParser([&] {
    const nlohmann::json doc = vergence::io::ParseJson(text, "fuzz.json");
    const auto cov = vergence::io::CovarianceFromJson(doc, "fuzz.json");
    const auto n = static_cast<Eigen::Index>(cov.parameters.size());
    FUZZ_CHECK(cov.matrix.rows() == n && cov.matrix.cols() == n, "matrix size");
    FUZZ_CHECK(cov.matrix.allFinite(), "non-finite covariance accepted");
    nlohmann::json matrix = nlohmann::json::array();
    for (Eigen::Index i = 0; i < n; ++i) {
      nlohmann::json row = nlohmann::json::array();
      for (Eigen::Index j = 0; j < n; ++j) row.push_back(cov.matrix(i, j));
      matrix.push_back(row);
    }
    const nlohmann::json written = {
        {"covariance", {{"parameters", cov.parameters}, {"matrix", matrix}}}};
    vergence::geometry::RigCovariance again;
    try {
      again = vergence::io::CovarianceFromJson(
          vergence::io::ParseJson(written.dump(), "rewritten.json"), "rewritten.json");
    } catch (const vergence::InputError& e) {
      FUZZ_CHECK(false, std::string("the written covariance is rejected: ") + e.what());
    }
    FUZZ_CHECK(again.parameters == cov.parameters && again.matrix == cov.matrix,
               "covariance changed in the round trip");
  });
  return 0;
}
