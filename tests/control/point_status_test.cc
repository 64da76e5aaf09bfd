// control/point_status.h: the branch-free first failure.
#include "vergence/control/point_status.h"

#include <gtest/gtest.h>

namespace vergence::control {
namespace {

// FirstFailure against the checks written as Linearise makes them, one after the other, for
// every combination of outcomes.
TEST(PointStatus, FirstFailureIsTheFirstCheckThatFailsInLinearisesOrder) {
  for (int bits = 0; bits < 16; ++bits) {
    const bool in_front = bits & 1, triangulated = bits & 2, defined = bits & 4,
               interaction = bits & 8;
    PointStatus want = PointStatus::kOk;
    if (!in_front) {
      want = PointStatus::kBehindCamera;
    } else if (!triangulated) {
      want = PointStatus::kSingularTriangulation;
    } else if (!defined) {
      want = PointStatus::kEstimateInFocalPlane;
    } else if (!interaction) {
      want = PointStatus::kSingularInteraction;
    }
    EXPECT_EQ(FirstFailure(in_front, triangulated, defined, interaction),
              static_cast<uint8_t>(want))
        << "checks passed (bits: in front, triangulated, defined, interaction): " << bits;
  }
}

}  // namespace
}  // namespace vergence::control
