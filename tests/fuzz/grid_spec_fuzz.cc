// Fuzz target: grid axes "MIN:MAX:N" (ParseGridAxis) and number lists (ParseDoubleList),
// the text of --x/--y/--z and --theta/--point. Round trip: GridAxis::ToString (shortest
// round-trip digits) parsed again gives exactly the same axis; a list written back with
// shortest digits gives exactly the same numbers. Invariants: finite bounds, N >= 1,
// MIN < MAX when N >= 2, MIN == MAX when N == 1, finite samples at both ends.
#include <charconv>

#include "fuzz_common.h"
#include "vergence/util/grid.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = vergence::fuzz::Text(data, size);
  vergence::fuzz::RunParser([&] {
    const vergence::GridAxis axis = vergence::ParseGridAxis(text, "--x");
    FUZZ_CHECK(std::isfinite(axis.min) && std::isfinite(axis.max) && axis.n >= 1, text);
    FUZZ_CHECK(axis.n == 1 ? axis.min == axis.max : axis.min < axis.max, text);
    FUZZ_CHECK(std::isfinite(axis.Value(0)) && std::isfinite(axis.Value(axis.n - 1)) &&
                   std::isfinite(axis.Step()),
               "non-finite samples from '" + text + "'");
    const vergence::GridAxis again = vergence::ParseGridAxis(axis.ToString(), "--x");
    FUZZ_CHECK(again.min == axis.min && again.max == axis.max && again.n == axis.n,
               text + " -> " + axis.ToString());
  });
  vergence::fuzz::RunParser([&] {
    const std::vector<double> list = vergence::ParseDoubleList(text, "--theta");
    std::string written;
    for (double v : list) {
      FUZZ_CHECK(std::isfinite(v), "non-finite list entry from '" + text + "'");
      char buf[32];
      if (!written.empty()) written += ',';
      written.append(buf, std::to_chars(buf, buf + sizeof(buf), v).ptr);
    }
    FUZZ_CHECK(vergence::ParseDoubleList(written, "--theta") == list, text + " -> " + written);
  });
  return 0;
}
