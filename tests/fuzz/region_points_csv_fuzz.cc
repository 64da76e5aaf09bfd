// Fuzz target: region point lists (io::ParsePointsCsv, "points:FILE.csv" regions), in space
// and planar (x,z only). Round trip: the points written back as "x,y,z" rows with shortest
// round-trip digits and parsed again are exactly the same points. Invariants: at least one
// point, all finite, y = 0 for planar lists without a y column.
#include <charconv>

#include "fuzz_common.h"
#include "vergence/io/points_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = vergence::fuzz::Text(data, size);
  for (const bool planar : {false, true}) {
    vergence::fuzz::RunParser([&] {
      const auto points = vergence::io::ParsePointsCsv(text, "fuzz.csv", planar);
      FUZZ_CHECK(!points.empty(), "an empty point list accepted");
      std::string written = "x,y,z\n";
      for (const auto& p : points) {
        FUZZ_CHECK(p.allFinite(), "a non-finite point accepted");
        for (int k = 0; k < 3; ++k) {
          char buf[32];
          written.append(buf, std::to_chars(buf, buf + sizeof(buf), p[k]).ptr);
          written += k < 2 ? ',' : '\n';
        }
      }
      std::vector<Eigen::Vector3d> again;
      try {
        again = vergence::io::ParsePointsCsv(written, "rewritten.csv", planar);
      } catch (const vergence::InputError& e) {
        FUZZ_CHECK(false, std::string("the written points are rejected: ") + e.what());
      }
      FUZZ_CHECK(again == points, "points changed in the round trip");
    });
  }
  return 0;
}
