// Fuzz target: point observations (io::ParsePointObservations). The library has no writer
// for them; the check is an invariant one: every accepted row lies inside the bounds given
// (sample < num_samples, camera < num_cameras, point >= 0), has finite pixels and its line
// number, and a second parse of the same text gives the same rows (determinism).
#include "fuzz_common.h"
#include "vergence/io/motions_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The first two bytes choose the bounds (a log of 0..255 samples, 0..3 cameras).
  if (size < 2) return 0;
  const int num_samples = data[0];
  const int num_cameras = data[1] % 4;
  const std::string text = vergence::fuzz::Text(data + 2, size - 2);
  vergence::fuzz::RunParser([&] {
    const auto obs =
        vergence::io::ParsePointObservations(text, "fuzz.csv", num_samples, num_cameras);
    for (const auto& o : obs) {
      FUZZ_CHECK(o.sample >= 0 && o.sample < num_samples, "idx out of bounds accepted");
      FUZZ_CHECK(o.camera >= 0 && o.camera < num_cameras, "cam out of bounds accepted");
      FUZZ_CHECK(o.point >= 0, "negative point_id accepted");
      FUZZ_CHECK(o.uv.allFinite(), "non-finite pixel accepted");
      FUZZ_CHECK(o.line >= 1, "row without its line number");
    }
    const auto again =
        vergence::io::ParsePointObservations(text, "fuzz.csv", num_samples, num_cameras);
    FUZZ_CHECK(again.size() == obs.size(), "second parse differs");
    for (size_t i = 0; i < obs.size(); ++i) {
      FUZZ_CHECK(again[i].sample == obs[i].sample && again[i].camera == obs[i].camera &&
                     again[i].point == obs[i].point && again[i].uv == obs[i].uv,
                 "second parse differs");
    }
  });
  return 0;
}
