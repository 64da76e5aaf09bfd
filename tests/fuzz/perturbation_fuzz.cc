// Fuzz target: perturbation specs "CAM.PARAM=VALUE,..." (geometry::ParsePerturbation) against
// the paper rig, applied and validated as --perturb does (ApplyPerturbation, ValidateRig).
// Round trip: the parsed parameters written back as NAME=VALUE (ParameterName, UserValue,
// shortest digits) parse to the same parameters (camera, kind exactly; the SI value to
// 1e-12 relative: degrees to radians and back). Invariant: a rig that passes ValidateRig
// after the perturbation is finite everywhere.
#include <charconv>

#include "fuzz_common.h"
#include "paper_rig.h"
#include "vergence/geometry/perturb.h"

namespace {

bool Finite(const vergence::geometry::Rig& rig) {
  for (const auto& cam : rig.cameras) {
    if (!cam.K.allFinite() || !cam.R.allFinite() || !cam.c.allFinite()) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace g = vergence::geometry;
  const std::string text = vergence::fuzz::Text(data, size);
  const g::Rig& rig = vergence::fuzz::PaperRig();
  vergence::fuzz::RunParser([&] {
    const std::vector<g::RigParameter> params = g::ParsePerturbation(rig, text);
    FUZZ_CHECK(!params.empty(), "an empty perturbation accepted");
    std::string written;
    for (const g::RigParameter& p : params) {
      FUZZ_CHECK(std::isfinite(p.value), "a non-finite value accepted");
      char buf[32];
      if (!written.empty()) written += ',';
      written += g::ParameterName(rig, p) + "=";
      written.append(buf, std::to_chars(buf, buf + sizeof(buf), g::UserValue(p)).ptr);
    }
    std::vector<g::RigParameter> again;
    try {
      again = g::ParsePerturbation(rig, written);
    } catch (const vergence::InputError& e) {
      FUZZ_CHECK(false, written + " is rejected: " + e.what());
    }
    FUZZ_CHECK(again.size() == params.size(), written);
    for (size_t i = 0; i < params.size(); ++i) {
      FUZZ_CHECK(again[i].camera == params[i].camera && again[i].kind == params[i].kind &&
                     vergence::fuzz::Near(again[i].value, params[i].value),
                 text + " -> " + written);
    }
    const g::Rig applied = g::ApplyPerturbation(rig, text);
    g::ValidateRig(applied, "--perturb result");
    FUZZ_CHECK(Finite(applied), "a non-finite rig passed ValidateRig after '" + text + "'");
  });
  return 0;
}
