// Fuzz target: the tables of an image-folder recording (recording/image_folder.h):
// poses.csv (ParseFolderPoses) and images.csv (ParseFolderImages), and the exact seconds both
// use (ParseSecondsToNs). Accepted tables hold what the format promises (finite positions,
// unit quaternions, non-decreasing pose times, camera names that are file names) and, written
// back with nine decimals for the time and 17 significant digits for the rest, parse to the
// same values: times to the nanosecond, the rest to the last bit.
#include <Eigen/Geometry>
#include <cinttypes>
#include <cmath>

#include "fuzz_common.h"
#include "vergence/recording/image_folder.h"

namespace {

using vergence::recording::FolderImage;
using vergence::recording::FolderPose;

std::string Seconds(std::int64_t ns) {
  char buf[48];
  const std::uint64_t a = ns < 0 ? 0 - static_cast<std::uint64_t>(ns) : ns;
  std::snprintf(buf, sizeof buf, "%s%" PRIu64 ".%09" PRIu64, ns < 0 ? "-" : "", a / 1000000000u,
                a % 1000000000u);
  return buf;
}

std::string Number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void CheckPoses(const std::string& text) {
  vergence::fuzz::RunParser([&] {
    const std::vector<FolderPose> poses = vergence::recording::ParseFolderPoses(text, "poses.csv");
    FUZZ_CHECK(!poses.empty(), "an empty table accepted");
    std::string csv = "t,x,y,z,qw,qx,qy,qz\n";
    for (size_t i = 0; i < poses.size(); ++i) {
      const FolderPose& p = poses[i];
      FUZZ_CHECK(p.pose.translation.allFinite(), "a non-finite position accepted");
      FUZZ_CHECK(std::abs(p.pose.rotation.norm() - 1.0) < 1e-12, "a quaternion not normalised");
      FUZZ_CHECK(i == 0 || p.t_ns >= poses[i - 1].t_ns, "times going backwards accepted");
      FUZZ_CHECK(p.line >= 2, "a pose without its line");
      const Eigen::Quaterniond& q = p.pose.rotation;
      csv += Seconds(p.t_ns) + "," + Number(p.pose.translation.x()) + "," +
             Number(p.pose.translation.y()) + "," + Number(p.pose.translation.z()) + "," +
             Number(q.w()) + "," + Number(q.x()) + "," + Number(q.y()) + "," + Number(q.z()) + "\n";
    }
    std::vector<FolderPose> again;
    try {
      again = vergence::recording::ParseFolderPoses(csv, "rewritten.csv");
    } catch (const vergence::InputError& e) {
      FUZZ_CHECK(false, std::string("the rewritten table is rejected: ") + e.what());
    }
    FUZZ_CHECK(again.size() == poses.size(), "pose count changed");
    for (size_t i = 0; i < poses.size(); ++i) {
      FUZZ_CHECK(again[i].t_ns == poses[i].t_ns, "time of pose " + std::to_string(i));
      FUZZ_CHECK(again[i].pose.translation == poses[i].pose.translation,
                 "position of pose " + std::to_string(i));
      FUZZ_CHECK(again[i].pose.rotation.angularDistance(poses[i].pose.rotation) < 1e-12,
                 "orientation of pose " + std::to_string(i));
    }
  });
}

void CheckImages(const std::string& text) {
  vergence::fuzz::RunParser([&] {
    const std::vector<FolderImage> images =
        vergence::recording::ParseFolderImages(text, "images.csv", "IN");
    FUZZ_CHECK(!images.empty(), "an empty table accepted");
    std::string csv = "t,camera,file\n";
    for (const FolderImage& im : images) {
      FUZZ_CHECK(!im.camera.empty() && im.camera.find('/') == std::string::npos &&
                     im.camera != "." && im.camera != "..",
                 "a camera name that is not a file name: '" + im.camera + "'");
      FUZZ_CHECK(im.path.rfind("IN/", 0) == 0 && im.path.size() > 3, "a file outside the folder");
      FUZZ_CHECK(im.where.rfind("images.csv:", 0) == 0, "an image without its line");
      csv += Seconds(im.t_ns) + "," + im.camera + "," + im.path.substr(3) + "\n";
    }
    std::vector<FolderImage> again;
    try {
      again = vergence::recording::ParseFolderImages(csv, "rewritten.csv", "IN");
    } catch (const vergence::InputError& e) {
      FUZZ_CHECK(false, std::string("the rewritten table is rejected: ") + e.what());
    }
    FUZZ_CHECK(again.size() == images.size(), "image count changed");
    for (size_t i = 0; i < images.size(); ++i) {
      FUZZ_CHECK(again[i].t_ns == images[i].t_ns && again[i].camera == images[i].camera &&
                     again[i].path == images[i].path,
                 "image " + std::to_string(i) + " changed");
    }
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = vergence::fuzz::Text(data, size);
  CheckPoses(text);
  CheckImages(text);
  // Exact seconds: a parsed time written back with nine decimals parses to itself.
  const std::string first = text.substr(0, text.find_first_of(",\n"));
  std::int64_t ns = 0;
  if (vergence::recording::ParseSecondsToNs(first, &ns)) {
    std::int64_t again = 0;
    FUZZ_CHECK(vergence::recording::ParseSecondsToNs(Seconds(ns), &again) && again == ns,
               "seconds '" + first + "' do not round-trip");
  }
  return 0;
}
