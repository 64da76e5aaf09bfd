// Rig validation and camera selection (geometry/rig.h).
#include "vergence/geometry/rig.h"

#include <gtest/gtest.h>

#include <cmath>

#include "testing/input_error.h"
#include "testing/rigs.h"
#include "vergence/geometry/camera.h"
#include "vergence/util/error.h"

namespace vergence::geometry {
namespace {

using testing::ExpectInputError;

Rig ThreeCameras() {
  Rig rig = testing::PaperLikeRig();
  Camera third = rig.cameras[0];
  third.name = "top";
  third.c = Eigen::Vector3d(0, 0.2, 0);
  rig.cameras.push_back(third);
  return rig;
}

TEST(Rig, FindCameraByNameOrOneBasedNumber) {
  const Rig rig = ThreeCameras();
  EXPECT_EQ(FindCamera(rig, "left"), 0);
  EXPECT_EQ(FindCamera(rig, "right"), 1);
  EXPECT_EQ(FindCamera(rig, "top"), 2);
  EXPECT_EQ(FindCamera(rig, "1"), 0);
  EXPECT_EQ(FindCamera(rig, "3"), 2);
  // The last two found by fuzzing (servo_fault): std::stol threw out_of_range on numbers
  // beyond a long ("internal error" from `--perturb 1222...2.y=1`).
  for (const char* absent :
       {"0", "4", "", "-1", "1x", "Left", " 1", "99999999999999999999", "4294967297"}) {
    EXPECT_EQ(FindCamera(rig, absent), -1) << "'" << absent << "'";
  }
  Rig named = rig;
  named.cameras[1].name = "1";  // a name wins over a number
  EXPECT_EQ(FindCamera(named, "1"), 1);
  EXPECT_EQ(FindCamera(named, "2"), 1);
}

TEST(Rig, SelectStereoPairKeepsTheOrderAsked) {
  const Rig rig = ThreeCameras();
  const Rig pair = SelectStereoPair(rig, "top,left", "r.json");
  ASSERT_EQ(pair.cameras.size(), 2u);
  EXPECT_EQ(pair.cameras[0].name, "top");
  EXPECT_EQ(pair.cameras[1].name, "left");
  EXPECT_EQ(SelectStereoPair(rig, "2,3", "r.json").cameras[0].name, "right");
  const Rig two = testing::PaperLikeRig();
  EXPECT_EQ(SelectStereoPair(two, "", "r.json").cameras.size(), 2u);
  ExpectInputError([&] { SelectStereoPair(rig, "", "r.json"); },
                   "needs exactly two cameras, the rig has 3");
  ExpectInputError([&] { SelectStereoPair(rig, "left,nope", "r.json"); }, "no camera named 'nope'");
  ExpectInputError([&] { SelectStereoPair(rig, "left,1", "r.json"); }, "same camera twice");
  ExpectInputError([&] { SelectStereoPair(rig, "left", "r.json"); }, "'left'");
  ExpectInputError([&] { SelectStereoPair(rig, "1,2,3", "r.json"); }, "'1,2,3'");
}

TEST(Rig, ValidateAcceptsThePaperRigsAndNamesWhatIsWrong) {
  EXPECT_NO_THROW(ValidateRig(testing::PaperRig(), "paper.json"));
  EXPECT_NO_THROW(ValidateRig(testing::PaperLikeRig(), "x"));
  ExpectInputError([] { ValidateRig(Rig{}, "r.json"); },
                   "r.json: field 'cameras': the rig has no cameras");
  Rig rig = testing::PaperRig();
  rig.cameras[1].K(1, 1) = 0;
  ExpectInputError([&] { ValidateRig(rig, "r.json"); }, "field 'cameras[1] (right).K'");
  rig = testing::PaperRig();
  rig.cameras[0].K(2, 2) = 2;
  ExpectInputError([&] { ValidateRig(rig, "r.json"); }, "the last row of K must be [0, 0, 1]");
  rig = testing::PaperRig();
  rig.cameras[0].distortion[1] = std::nan("");
  ExpectInputError([&] { ValidateRig(rig, "r.json"); }, "cameras[0] (left).distortion");
  rig = testing::PaperRig();
  rig.cameras[0].c.z() = INFINITY;
  ExpectInputError([&] { ValidateRig(rig, "r.json"); }, "cameras[0] (left).c");
  rig = testing::PaperRig();
  rig.cameras[1].R = RotX(0.1) * rig.cameras[1].R * 1.001;  // not orthonormal
  ExpectInputError([&] { ValidateRig(rig, "r.json"); }, "cameras[1] (right).R");
  rig = testing::PaperRig();
  rig.cameras[1].name = rig.cameras[0].name;  // a name picks one camera
  ExpectInputError([&] { ValidateRig(rig, "r.json"); },
                   "r.json: field 'cameras[1].name': duplicate camera name 'left'");
}

TEST(Rig, PosesAreRequiredOnlyWhenAsked) {
  Rig rig = testing::PaperRig();
  for (Camera& c : rig.cameras) c.has_extrinsics = false;
  ExpectInputError([&] { ValidateRig(rig, "i.json"); }, "the camera has no pose");
  RigCheckOptions o;
  o.require_extrinsics = false;
  EXPECT_NO_THROW(ValidateRig(rig, "i.json", o));
  // Without poses the centres are not compared (they are all zero here).
  for (Camera& c : rig.cameras) c.c.setZero();
  EXPECT_NO_THROW(ValidateRig(rig, "i.json", o));
  // A looser tolerance accepts a slightly non-orthonormal R.
  rig = testing::PaperRig();
  rig.cameras[0].R *= 1 + 1e-5;
  EXPECT_THROW(ValidateRig(rig, "r.json"), InputError);
  o = RigCheckOptions{};
  o.orthonormal_tol = 1e-4;
  EXPECT_NO_THROW(ValidateRig(rig, "r.json", o));
}

}  // namespace
}  // namespace vergence::geometry
