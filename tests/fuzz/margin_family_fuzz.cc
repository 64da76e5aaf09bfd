// Fuzz target: margin perturbation families (stability::ParseFamily) for the planar problem
// and the paper rig (the first byte chooses). Round trip: the family written back in its
// explicit form (NAME=SCALE per parameter, shortest digits; "inward+" for a one-sided one)
// parses to the same names, scales, units and typed parameters. Invariants: one name, scale
// and unit per parameter, finite scales, no name twice.
#include <charconv>
#include <set>

#include "fuzz_common.h"
#include "paper_rig.h"
#include "vergence/stability/margin.h"

namespace {

using vergence::stability::MapProblem;

const MapProblem& Problem(bool planar) {
  static const MapProblem rig_problem = [] {
    MapProblem p;
    p.planar = false;
    p.estimate = vergence::fuzz::PaperRig();
    p.truth = p.estimate;
    return p;
  }();
  static const MapProblem planar_problem = [] {
    MapProblem p;
    p.planar = true;
    return p;
  }();
  return planar ? planar_problem : rig_problem;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using vergence::stability::PerturbationFamily;
  if (size < 1) return 0;
  const MapProblem& problem = Problem(data[0] & 1);
  const std::string text = vergence::fuzz::Text(data + 1, size - 1);
  vergence::fuzz::RunParser([&] {
    const PerturbationFamily f = vergence::stability::ParseFamily(text, problem);
    const size_t n = f.names.size();
    FUZZ_CHECK(n > 0 && f.scales.size() == n && f.units.size() == n, text);
    FUZZ_CHECK(problem.planar ? f.planar.size() == n : f.parameters.size() == n, text);
    FUZZ_CHECK(std::set<std::string>(f.names.begin(), f.names.end()).size() == n,
               "a name twice in " + text);
    std::string written;
    for (size_t i = 0; i < n; ++i) {
      FUZZ_CHECK(std::isfinite(f.scales[i]), "a non-finite scale accepted: " + text);
      char buf[32];
      if (!written.empty()) written += ',';
      written += f.names[i] + (f.one_sided ? "+=" : "=");
      written.append(buf, std::to_chars(buf, buf + sizeof(buf), f.scales[i]).ptr);
    }
    PerturbationFamily again;
    try {
      again = vergence::stability::ParseFamily(written, problem);
    } catch (const vergence::InputError& e) {
      FUZZ_CHECK(false, text + " -> " + written + " is rejected: " + e.what());
    }
    FUZZ_CHECK(again.names == f.names && again.scales == f.scales && again.units == f.units &&
                   again.one_sided == f.one_sided && again.planar == f.planar,
               text + " -> " + written);
    for (size_t i = 0; i < f.parameters.size(); ++i) {
      FUZZ_CHECK(again.parameters[i].camera == f.parameters[i].camera &&
                     again.parameters[i].kind == f.parameters[i].kind,
                 text + " -> " + written);
    }
  });
  return 0;
}
