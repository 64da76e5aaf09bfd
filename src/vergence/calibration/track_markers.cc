#include "vergence/calibration/track_markers.h"

#include <filesystem>
#include <map>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include "vergence/imaging/image_file.h"
#include "vergence/util/error.h"
#include "vergence/util/progress.h"
#include "vergence/util/suggest.h"

namespace vergence::calibration {
namespace {

const std::map<std::string, cv::aruco::PREDEFINED_DICTIONARY_NAME>& Dictionaries() {
  static const std::map<std::string, cv::aruco::PREDEFINED_DICTIONARY_NAME> d = {
      {"4X4_50", cv::aruco::DICT_4X4_50},
      {"4X4_100", cv::aruco::DICT_4X4_100},
      {"4X4_250", cv::aruco::DICT_4X4_250},
      {"4X4_1000", cv::aruco::DICT_4X4_1000},
      {"5X5_50", cv::aruco::DICT_5X5_50},
      {"5X5_100", cv::aruco::DICT_5X5_100},
      {"5X5_250", cv::aruco::DICT_5X5_250},
      {"5X5_1000", cv::aruco::DICT_5X5_1000},
      {"6X6_50", cv::aruco::DICT_6X6_50},
      {"6X6_100", cv::aruco::DICT_6X6_100},
      {"6X6_250", cv::aruco::DICT_6X6_250},
      {"6X6_1000", cv::aruco::DICT_6X6_1000},
      {"7X7_50", cv::aruco::DICT_7X7_50},
      {"7X7_100", cv::aruco::DICT_7X7_100},
      {"7X7_250", cv::aruco::DICT_7X7_250},
      {"7X7_1000", cv::aruco::DICT_7X7_1000},
      {"ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL}};
  return d;
}

std::string Expand(const std::string& pattern, int pose, int camera) {
  std::string out;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] == '{') {
      const size_t end = pattern.find('}', i);
      if (end != std::string::npos) {
        const std::string key = pattern.substr(i + 1, end - i - 1);
        if (!key.empty() && key.find_first_not_of('N') == std::string::npos) {
          std::string n = std::to_string(pose);
          while (n.size() < key.size()) n = "0" + n;
          out += n;
          i = end;
          continue;
        }
        if (key == "C") {
          out += std::to_string(camera);
          i = end;
          continue;
        }
      }
    }
    out += pattern[i];
  }
  return out;
}

}  // namespace

std::vector<std::string> MarkerDictionaries() {
  std::vector<std::string> names;
  for (const auto& [name, id] : Dictionaries()) names.push_back(name);
  return names;
}

void TrackMarkersOptions::Check() const {
  util::ParseChoice("dictionary", dictionary, MarkerDictionaries());
  Require(marker_id >= 0, Param("marker_id") + ": must be >= 0");
  Require(corner >= 0 && corner <= 3,
          Param("corner") + ": must be 0, 1, 2 or 3 (OpenCV corner order)");
  Require(num_cameras >= 1, Param("num_cameras") + ": must be >= 1");
  Require(pattern.find("{N") != std::string::npos && pattern.find("{C}") != std::string::npos,
          Param("pattern") + ": needs {N..} (pose number) and {C} (camera number), got '" +
              pattern + "'");
}

TrackedMarkers TrackMarkers(const io::MotionLog& poses, const std::string& image_dir,
                            const TrackMarkersOptions& options) {
  options.Check();
  Require(std::filesystem::is_directory(image_dir), "the image folder does not exist", image_dir);
  const cv::Ptr<cv::aruco::Dictionary> dict =
      cv::aruco::getPredefinedDictionary(Dictionaries().at(options.dictionary));
  const cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  if (options.subpixel) params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  TrackedMarkers out;
  out.log = poses;
  out.log.num_cameras = options.num_cameras;
  Progress progress("track-markers", static_cast<int64_t>(out.log.samples.size()),
                    options.progress);
  for (size_t s = 0; s < out.log.samples.size(); ++s) {
    io::MotionSample& sample = out.log.samples[s];
    sample.pixels.assign(options.num_cameras, std::nullopt);
    for (int c = 0; c < options.num_cameras; ++c) {
      const std::string path =
          (std::filesystem::path(image_dir) / Expand(options.pattern, static_cast<int>(s), c))
              .string();
      if (!std::filesystem::exists(path)) continue;
      imaging::Image grey = imaging::ReadImage(path, 1);
      const cv::Mat image(grey.height, grey.width, CV_8UC1, grey.pixels.data());
      ++out.images_read;
      std::vector<std::vector<cv::Point2f>> corners;
      std::vector<int> ids;
      cv::aruco::detectMarkers(image, dict, corners, ids, params);
      for (size_t k = 0; k < ids.size(); ++k) {
        if (ids[k] != options.marker_id) continue;
        ++out.detections;
        const cv::Point2f& p = corners[k][options.corner];
        sample.pixels[c] = Eigen::Vector2d(p.x, p.y);
        for (int j = 0; j < 4; ++j) {
          out.corners.push_back(
              {static_cast<int>(s), c, j, Eigen::Vector2d(corners[k][j].x, corners[k][j].y), 0});
        }
        break;
      }
    }
    progress.Add();
  }
  progress.Finish();
  return out;
}

}  // namespace vergence::calibration
