// Fuzz target: rig documents (io::ParseJson, io::RigFromJson, geometry::ValidateRig), with
// the "std" and "covariance" that calibrate writes (io::CovarianceFromJson when present).
// Round trip: an accepted rig written by io::RigToJson over the document read (so its
// unknown keys, "std" and "covariance" among them, survive), dumped, parsed and read again
// gives the same rig (the same JSON from RigToJson, numbers exactly) and the same covariance.
#include "fuzz_common.h"
#include "vergence/io/covariance_json.h"
#include "vergence/io/rig_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = vergence::fuzz::Text(data, size);
  for (const bool require_extrinsics : {true, false}) {
    vergence::fuzz::RunParser([&] {
      const nlohmann::json doc = vergence::io::ParseJson(text, "fuzz.json");
      const vergence::geometry::Rig rig = vergence::io::RigFromJson(doc, "fuzz.json");
      vergence::geometry::RigCheckOptions check;
      check.require_extrinsics = require_extrinsics;
      vergence::geometry::ValidateRig(rig, "fuzz.json", check);
      const bool has_cov = doc.is_object() && doc.contains("covariance");
      vergence::geometry::RigCovariance cov;
      if (has_cov) cov = vergence::io::CovarianceFromJson(doc, "fuzz.json");

      const std::string rewritten = vergence::io::RigToJson(rig, &doc).dump(1);
      nlohmann::json doc2;
      vergence::geometry::Rig rig2;
      try {
        doc2 = vergence::io::ParseJson(rewritten, "rewritten.json");
        rig2 = vergence::io::RigFromJson(doc2, "rewritten.json");
        vergence::geometry::ValidateRig(rig2, "rewritten.json", check);
      } catch (const vergence::InputError& e) {
        FUZZ_CHECK(false, std::string("the writer's output is rejected: ") + e.what());
      }
      FUZZ_CHECK(vergence::io::RigToJson(rig2) == vergence::io::RigToJson(rig),
                 "rig changed in the round trip:\n" + vergence::io::RigToJson(rig).dump() + "\n" +
                     vergence::io::RigToJson(rig2).dump());
      FUZZ_CHECK(rig2.cameras.size() == rig.cameras.size(), "camera count changed");
      if (has_cov) {
        const auto cov2 = vergence::io::CovarianceFromJson(doc2, "rewritten.json");
        FUZZ_CHECK(cov2.parameters == cov.parameters && cov2.matrix == cov.matrix,
                   "covariance changed in the round trip");
      }
    });
  }
  return 0;
}
