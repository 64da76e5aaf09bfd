// Fault specs KIND@TIME[+DURATION][:ARGS] (sim/faults.h): the parsed fields, the active
// window [T, T + D), and errors that name the spec.
#include "vergence/sim/faults.h"

#include <gtest/gtest.h>

#include "testing/input_error.h"

namespace vergence::sim {
namespace {

using testing::ExpectInputError;

TEST(Faults, ParsesEveryKind) {
  const Fault move = ParseFault("move@5:1.y=0.03,1.yaw=3");
  EXPECT_EQ(move.kind, Fault::Kind::kMove);
  EXPECT_EQ(move.t, 5);
  EXPECT_EQ(move.duration, 0);
  EXPECT_EQ(move.perturbation, "1.y=0.03,1.yaw=3");
  EXPECT_EQ(move.spec, "move@5:1.y=0.03,1.yaw=3");

  const Fault drop = ParseFault("drop@0.5+0.3");
  EXPECT_EQ(drop.kind, Fault::Kind::kDrop);
  EXPECT_EQ(drop.t, 0.5);
  EXPECT_EQ(drop.duration, 0.3);
  EXPECT_EQ(drop.probability, 1);  // default: every frame in the window
  EXPECT_EQ(ParseFault("drop@1+2:0.25").probability, 0.25);

  const Fault lose = ParseFault("lose@3+0.3:right");
  EXPECT_EQ(lose.kind, Fault::Kind::kLose);
  EXPECT_EQ(lose.t, 3);
  EXPECT_EQ(lose.duration, 0.3);
  EXPECT_EQ(lose.camera, "right");
  EXPECT_EQ(ParseFault("lose@0+1:2").camera, "2");

  const Fault spike = ParseFault("spike@6.01+0.5:0.2");
  EXPECT_EQ(spike.kind, Fault::Kind::kSpike);
  EXPECT_EQ(spike.t, 6.01);
  EXPECT_EQ(spike.duration, 0.5);
  EXPECT_EQ(spike.extra_s, 0.2);

  EXPECT_EQ(ToString(Fault::Kind::kMove), "move");
  EXPECT_EQ(ToString(Fault::Kind::kDrop), "drop");
  EXPECT_EQ(ToString(Fault::Kind::kLose), "lose");
  EXPECT_EQ(ToString(Fault::Kind::kSpike), "spike");
}

TEST(Faults, ActiveFromTheStartUpToButNotIncludingTheEnd) {
  const Fault f = ParseFault("drop@1+0.5");
  EXPECT_FALSE(f.Active(0.999));
  EXPECT_TRUE(f.Active(1.0));
  EXPECT_TRUE(f.Active(1.25));
  EXPECT_TRUE(f.Active(1.499));
  EXPECT_FALSE(f.Active(1.5));
  EXPECT_FALSE(ParseFault("move@2:1.x=0.01").Active(2.0));  // a move is an instant
}

TEST(Faults, ErrorsNameTheSpecAndWhatIsMissing) {
  ExpectInputError([] { ParseFault("move"); }, "fault 'move': expected move@T:SPEC");
  ExpectInputError([] { ParseFault("@1"); }, "fault '@1'");
  ExpectInputError([] { ParseFault("bump@2:1.x=1"); }, "unknown kind 'bump'");
  ExpectInputError([] { ParseFault("move@2"); }, "needs the perturbation");
  ExpectInputError([] { ParseFault("move@2+1:1.x=1"); }, "a move happens at one time");
  ExpectInputError([] { ParseFault("drop@2"); }, "needs a duration");
  ExpectInputError([] { ParseFault("drop@2+1:0"); }, "P must be in (0, 1]");
  ExpectInputError([] { ParseFault("drop@2+1:1.5"); }, "P must be in (0, 1]");
  ExpectInputError([] { ParseFault("drop@-1+1"); }, "the time must be >= 0 s");
  ExpectInputError([] { ParseFault("drop@1+0"); }, "the duration must be > 0 s");
  ExpectInputError([] { ParseFault("lose@1+1"); }, "needs a duration and a camera");
  ExpectInputError([] { ParseFault("spike@1+1"); }, "needs a duration and the extra latency");
  ExpectInputError([] { ParseFault("spike@1+1:-0.1"); }, "the extra latency must be > 0 s");
  ExpectInputError([] { ParseFault("spike@x+1:0.1"); }, "fault 'spike@x+1:0.1'");
}

}  // namespace
}  // namespace vergence::sim
