// Fuzz target: the recorded run's CSV (identify::ParseLoopLogCsv, both layouts) and the
// identified loop's JSON (identify::ParseLoopJson). Invariants of an accepted run: one time
// stamp, command, point and line per frame, stamps strictly increasing, commands finite, a
// point all finite or all NaN, lines increasing. Of an accepted loop: a period > 0, a delay
// >= 0, a gain > 0, response parameters NaN or > 0. Round trip: the run written back as the
// generic layout parses to the same frames.
#include <charconv>
#include <cmath>

#include "fuzz_common.h"
#include "vergence/identify/loop_json.h"
#include "vergence/identify/loop_log.h"

namespace {

void Append(std::string* s, double v) {
  if (std::isnan(v)) return;  // empty: not measured
  char buf[32];
  s->append(buf, std::to_chars(buf, buf + sizeof(buf), v).ptr);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vergence::identify;
  const std::string text = vergence::fuzz::Text(data, size);
  vergence::fuzz::RunParser([&] {
    const LoopLog log = ParseLoopLogCsv(text, "fuzz.csv");
    const size_t n = log.t.size();
    FUZZ_CHECK(log.u.size() == n && log.r.size() == n && log.line.size() == n, "column sizes");
    std::string written = "t,u_x,u_y,u_z,r_x,r_y,r_z\n";
    for (size_t i = 0; i < n; ++i) {
      FUZZ_CHECK(std::isfinite(log.t[i]) && log.u[i].allFinite(), "a non-finite value accepted");
      FUZZ_CHECK(i == 0 || (log.t[i] > log.t[i - 1] && log.line[i] > log.line[i - 1]),
                 "stamps or lines out of order accepted");
      FUZZ_CHECK(log.r[i].allFinite() || log.r[i].array().isNaN().all(), "a partial point");
      Append(&written, log.t[i]);
      for (int k = 0; k < 3; ++k) written += ',', Append(&written, log.u[i](k));
      for (int k = 0; k < 3; ++k) written += ',', Append(&written, log.r[i](k));
      written += '\n';
    }
    LoopLog again;
    try {
      again = ParseLoopLogCsv(written, "rewritten.csv");
    } catch (const vergence::InputError& e) {
      FUZZ_CHECK(false, std::string("the written run is rejected: ") + e.what());
    }
    FUZZ_CHECK(again.t == log.t && again.u == log.u, "frames changed in the round trip");
    for (size_t i = 0; i < n; ++i) {
      FUZZ_CHECK(again.r[i] == log.r[i] || (!again.r[i].allFinite() && !log.r[i].allFinite()),
                 "points changed in the round trip");
    }
  });
  vergence::fuzz::RunParser([&] {
    const IdentifiedLoop loop = ParseLoopJson(text, "fuzz.json");
    FUZZ_CHECK(loop.period > 0 && loop.delay >= 0 && loop.gain > 0, "a bad timing accepted");
    for (double v : {loop.time_constant, loop.natural_frequency, loop.damping}) {
      FUZZ_CHECK(std::isnan(v) || v > 0, "a bad response parameter accepted");
    }
  });
  return 0;
}
