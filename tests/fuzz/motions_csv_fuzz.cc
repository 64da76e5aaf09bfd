// Fuzz target: motion logs (io::ParseMotions), with and without required pixel columns.
// Round trip: an accepted log written by io::MotionsToCsv and parsed again gives the same
// samples (to the writer's precision: 9 digits after the point for positions and
// quaternions, 4 for times and pixels) and the same tracked/untracked pattern.
#include "fuzz_common.h"
#include "vergence/io/motions_csv.h"

namespace {

using vergence::fuzz::Near;
using vergence::io::MotionLog;

void CheckSame(const MotionLog& a, const MotionLog& b) {
  FUZZ_CHECK(a.num_cameras == b.num_cameras, "camera count changed");
  FUZZ_CHECK(a.has_orientations == b.has_orientations, "orientations appeared or vanished");
  FUZZ_CHECK(a.samples.size() == b.samples.size(), "sample count changed");
  for (size_t i = 0; i < a.samples.size(); ++i) {
    const auto& sa = a.samples[i];
    const auto& sb = b.samples[i];
    FUZZ_CHECK(Near(sa.t, sb.t, 0.5e-4), "t of sample " + std::to_string(i));
    for (int k = 0; k < 3; ++k)
      FUZZ_CHECK(Near(sa.position[k], sb.position[k], 1e-9),
                 "position of sample " + std::to_string(i));
    if (a.has_orientations) {
      FUZZ_CHECK((sa.orientation.coeffs() - sb.orientation.coeffs()).cwiseAbs().maxCoeff() < 1e-8,
                 "orientation of sample " + std::to_string(i));
    }
    FUZZ_CHECK(sa.pixels.size() == sb.pixels.size(), "pixel count of sample " + std::to_string(i));
    for (size_t c = 0; c < sa.pixels.size(); ++c) {
      FUZZ_CHECK(sa.pixels[c].has_value() == sb.pixels[c].has_value(),
                 "tracked flag of sample " + std::to_string(i));
      if (sa.pixels[c]) {
        for (int k = 0; k < 2; ++k)
          FUZZ_CHECK(Near((*sa.pixels[c])[k], (*sb.pixels[c])[k], 1e-4),
                     "pixel of sample " + std::to_string(i));
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = vergence::fuzz::Text(data, size);
  for (const bool require_pixels : {true, false}) {
    vergence::io::MotionReadOptions options;
    options.require_pixels = require_pixels;
    options.allow_empty = !require_pixels;
    vergence::fuzz::RunParser([&] {
      const MotionLog log = vergence::io::ParseMotions(text, "fuzz.csv", options);
      FUZZ_CHECK(!log.samples.empty() || options.allow_empty, "empty log accepted");
      for (const auto& s : log.samples) {
        FUZZ_CHECK(s.position.allFinite() && std::isfinite(s.t), "non-finite sample accepted");
        FUZZ_CHECK(static_cast<int>(s.pixels.size()) == log.num_cameras, "pixels per sample");
        for (const auto& p : s.pixels) FUZZ_CHECK(!p || p->allFinite(), "non-finite pixel");
      }
      const std::string csv = vergence::io::MotionsToCsv(log);
      MotionLog again;
      try {
        again = vergence::io::ParseMotions(csv, "rewritten.csv", options);
      } catch (const vergence::InputError& e) {
        FUZZ_CHECK(false, std::string("the writer's output is rejected: ") + e.what());
      }
      CheckSame(log, again);
    });
  }
  return 0;
}
