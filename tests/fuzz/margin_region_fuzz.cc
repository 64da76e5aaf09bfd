// Fuzz target: margin regions (stability::ParseRegion): box, point, disc and points:FILE,
// planar or not, with 1..8 region samples (the first byte chooses). "points:FILE" reads
// through a reader that knows one file (seed.csv, three points) and rejects every other name
// as io::ReadPointsCsv rejects a missing file. No writer exists (the description is the spec
// as given); checks: at least one point, all finite, y = 0 on planar regions, the
// description kept, and a second parse gives the same points (determinism).
#include "fuzz_common.h"
#include "vergence/stability/margin.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const bool planar = data[0] & 1;
  const int samples = 1 + ((data[0] >> 1) & 7);
  const std::string text = vergence::fuzz::Text(data + 1, size - 1);
  const vergence::stability::PointsReader reader = [](const std::string& file, bool planar) {
    if (file != "seed.csv") throw vergence::InputError("cannot open '" + file + "' (no such file)");
    return std::vector<Eigen::Vector3d>{{0, 0, 1}, {0.1, 0, 1}, {0.1, 0, 1.2}};
  };
  vergence::fuzz::RunParser([&] {
    const auto region = vergence::stability::ParseRegion(text, samples, planar, reader);
    FUZZ_CHECK(!region.points.empty(), "an empty region accepted: " + text);
    FUZZ_CHECK(region.description == text, "description");
    for (const auto& p : region.points) {
      FUZZ_CHECK(p.allFinite(), "a non-finite point in " + text);
      FUZZ_CHECK(!planar || p.y() == 0, "y != 0 in a planar region " + text);
    }
    const auto again = vergence::stability::ParseRegion(text, samples, planar, reader);
    FUZZ_CHECK(again.points == region.points, "second parse differs: " + text);
  });
  return 0;
}
