// Fuzz target: the robot's tool trajectory (io::ParseTrajectoryCsv, robot.csv of
// import-recording, calibrate --trajectory). Invariants: at least two rows, stamps strictly
// increasing, every value finite, unit quaternions, one line per row. Round trip: the rows
// written back with shortest round-trip digits parse to the same stamps and positions exactly
// and the same orientations to rounding.
#include <charconv>
#include <cmath>

#include "fuzz_common.h"
#include "vergence/io/trajectory_csv.h"

namespace {
void Append(std::string* out, double v, char end) {
  char buf[32];
  out->append(buf, std::to_chars(buf, buf + sizeof(buf), v).ptr);
  *out += end;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = vergence::fuzz::Text(data, size);
  vergence::fuzz::RunParser([&] {
    const vergence::io::Trajectory tr = vergence::io::ParseTrajectoryCsv(text, "robot.csv");
    FUZZ_CHECK(tr.t.size() >= 2, "a trajectory of fewer than two rows accepted");
    FUZZ_CHECK(tr.positions.size() == tr.t.size() && tr.orientations.size() == tr.t.size() &&
                   tr.lines.size() == tr.t.size(),
               "rows of different lengths");
    std::string written = "t,x,y,z,qw,qx,qy,qz\n";
    for (size_t k = 0; k < tr.t.size(); ++k) {
      FUZZ_CHECK(std::isfinite(tr.t[k]) && tr.positions[k].allFinite(), "a non-finite value");
      FUZZ_CHECK(k == 0 || tr.t[k] > tr.t[k - 1], "stamps that do not increase accepted");
      FUZZ_CHECK(std::abs(tr.orientations[k].norm() - 1.0) < 1e-12, "a quaternion not unit");
      const Eigen::Quaterniond& q = tr.orientations[k];
      Append(&written, tr.t[k], ',');
      for (int a = 0; a < 3; ++a) Append(&written, tr.positions[k][a], ',');
      Append(&written, q.w(), ',');
      Append(&written, q.x(), ',');
      Append(&written, q.y(), ',');
      Append(&written, q.z(), '\n');
    }
    vergence::io::Trajectory again;
    try {
      again = vergence::io::ParseTrajectoryCsv(written, "rewritten.csv");
    } catch (const vergence::InputError& e) {
      FUZZ_CHECK(false, std::string("the written trajectory is rejected: ") + e.what());
    }
    FUZZ_CHECK(again.t == tr.t && again.positions == tr.positions, "rows changed");
    for (size_t k = 0; k < tr.t.size(); ++k) {
      FUZZ_CHECK(again.orientations[k].coeffs().isApprox(tr.orientations[k].coeffs(), 1e-14),
                 "an orientation changed in the round trip");
    }
  });
  return 0;
}
