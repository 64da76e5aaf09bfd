// Fuzz target: servo fault specs (sim::ParseFault), and a move's perturbation against the
// paper rig as the servo loop applies it. The library has no fault writer (the spec is kept
// as given); checks: the documented invariants per kind (time >= 0 and finite, a duration
// > 0 for drop/lose/spike and none for move, P in (0, 1], extra latency > 0, the spec kept
// verbatim), and a second parse gives the same fault (determinism).
#include "fuzz_common.h"
#include "paper_rig.h"
#include "vergence/geometry/perturb.h"
#include "vergence/sim/faults.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using vergence::sim::Fault;
  const std::string text = vergence::fuzz::Text(data, size);
  vergence::fuzz::RunParser([&] {
    const Fault f = vergence::sim::ParseFault(text);
    FUZZ_CHECK(f.spec == text, "spec not kept verbatim");
    FUZZ_CHECK(std::isfinite(f.t) && f.t >= 0, text);
    if (f.kind == Fault::Kind::kMove) {
      FUZZ_CHECK(f.duration == 0 && !f.perturbation.empty(), text);
    } else {
      FUZZ_CHECK(std::isfinite(f.duration) && f.duration > 0, text);
    }
    if (f.kind == Fault::Kind::kDrop) FUZZ_CHECK(f.probability > 0 && f.probability <= 1, text);
    if (f.kind == Fault::Kind::kLose) FUZZ_CHECK(!f.camera.empty(), text);
    if (f.kind == Fault::Kind::kSpike) FUZZ_CHECK(std::isfinite(f.extra_s) && f.extra_s > 0, text);
    const Fault again = vergence::sim::ParseFault(text);
    FUZZ_CHECK(again.kind == f.kind && again.t == f.t && again.duration == f.duration &&
                   again.perturbation == f.perturbation && again.probability == f.probability &&
                   again.camera == f.camera && again.extra_s == f.extra_s,
               "second parse differs: " + text);
    if (f.kind == Fault::Kind::kMove) {
      vergence::fuzz::RunParser([&] {
        const auto moved =
            vergence::geometry::ApplyPerturbation(vergence::fuzz::PaperRig(), f.perturbation);
        vergence::geometry::ValidateRig(moved, "fault " + f.spec);
      });
    }
  });
  return 0;
}
