#include "vergence/calibration/track_markers.h"

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include "vergence/board/aruco.h"
#include "vergence/board/dictionary.h"
#include "vergence/calibration/board_detect.h"
#include "vergence/imaging/image_file.h"
#include "vergence/io/csv.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/progress.h"
#include "vergence/util/suggest.h"

namespace vergence::calibration {
namespace {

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

void TrackMarkersOptions::Check() const {
  util::ParseChoice("dictionary", dictionary, board::MarkerDictionaries());
  Require(marker_id >= 0, Param("marker_id") + ": must be >= 0");
  Require(corner >= 0 && corner <= 3,
          Param("corner") + ": must be 0, 1, 2 or 3 (OpenCV corner order)");
  Require(num_cameras >= 1, Param("num_cameras") + ": must be >= 1");
  Require(pattern.find("{N") != std::string::npos && pattern.find("{C}") != std::string::npos,
          Param("pattern") + ": needs {N..} (pose number) and {C} (camera number), got '" +
              pattern + "'");
}

namespace {

// Tracks the marker in the image of every (sample, camera) that `image_of` names (empty: none).
template <typename ImageOf>
TrackedMarkers TrackImages(const io::MotionLog& poses, int num_cameras,
                           const TrackMarkersOptions& options, ImageOf image_of) {
  const cv::Ptr<cv::aruco::Dictionary> dict = board::ArucoDictionary(options.dictionary);
  const cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  if (options.subpixel) params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  TrackedMarkers out;
  out.log = poses;
  out.log.num_cameras = num_cameras;
  Progress progress("track-markers", static_cast<int64_t>(out.log.samples.size()),
                    options.progress);
  for (size_t s = 0; s < out.log.samples.size(); ++s) {
    io::MotionSample& sample = out.log.samples[s];
    sample.pixels.assign(num_cameras, std::nullopt);
    for (int c = 0; c < num_cameras; ++c) {
      const std::string path = image_of(static_cast<int>(s), c);
      if (path.empty()) continue;
      imaging::Image grey = imaging::ReadImage(path, 1);
      const cv::Mat image(grey.height, grey.width, CV_8UC1, grey.pixels.data());
      ++out.images_read;
      if (options.board) {
        const BoardDetection d = DetectBoard(*options.board, grey, {}, path);
        out.views.push_back(
            {static_cast<int>(s), c, path, static_cast<int>(d.ids.size()), d.rejected});
        for (size_t k = 0; k < d.ids.size(); ++k) {
          out.corners.push_back({static_cast<int>(s), c, d.ids[k], d.pixels[k], 0});
        }
        out.detections += d.ids.empty() ? 0 : 1;
        continue;
      }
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

}  // namespace

TrackedMarkers TrackMarkers(const io::MotionLog& poses, const std::string& image_dir,
                            const TrackMarkersOptions& options) {
  options.Check();
  Require(std::filesystem::is_directory(image_dir), "the image folder does not exist", image_dir);
  return TrackImages(poses, options.num_cameras, options, [&](int s, int c) {
    const std::string path =
        (std::filesystem::path(image_dir) / Expand(options.pattern, s, c)).string();
    return std::filesystem::exists(path) ? path : std::string();
  });
}

TrackedMarkers TrackRecording(const std::string& folder, const TrackMarkersOptions& options) {
  TrackMarkersOptions checked = options;
  checked.num_cameras = 1;  // from the folder
  checked.pattern = TrackMarkersOptions().pattern;
  checked.Check();
  namespace fs = std::filesystem;
  Require(fs::is_directory(folder), "the recording folder does not exist", folder);
  const std::string report = (fs::path(folder) / "import.json").string();
  Require(fs::is_regular_file(report),
          "not an imported recording (no import.json: expected a folder written by "
          "import-recording)",
          folder);
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(ReadFile(report));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(report + ": not JSON (" + e.what() + ")");
  }
  Require(doc.is_object() && doc.value("format", "") == "vergence.import/1" &&
              doc.contains("cameras") && doc["cameras"].is_array(),
          "expected a vergence.import/1 document with a 'cameras' array", report);
  std::map<std::string, int> camera_index;
  for (const auto& cam : doc["cameras"]) {
    Require(cam.is_object() && cam.contains("name") && cam["name"].is_string(),
            "cameras: expected objects with a 'name'", report);
    camera_index[cam["name"].get<std::string>()] = static_cast<int>(camera_index.size());
  }
  const int num_cameras = static_cast<int>(camera_index.size());
  Require(num_cameras >= 1, "cameras: expected at least one camera", report);
  io::MotionReadOptions ro;
  ro.require_pixels = false;
  const io::MotionLog poses = io::ReadMotions((fs::path(folder) / "motions.csv").string(), ro);
  // images.csv: row,camera,t,file.
  const std::string list = (fs::path(folder) / "images.csv").string();
  const auto lines = io::CsvContentLines(ReadFile(list));
  Require(!lines.empty(), "empty file (expected the header row,camera,t,file)", list);
  std::map<std::string, int> col;
  const std::vector<io::CsvField> header = io::SplitCsvLine(lines.front().second);
  for (size_t i = 0; i < header.size(); ++i) col[header[i].text] = static_cast<int>(i);
  for (const char* name : {"row", "camera", "file"}) {
    Require(col.count(name) > 0, std::string("missing required column '") + name + "'", list,
            lines.front().first);
  }
  std::vector<std::vector<std::string>> files(poses.samples.size(),
                                              std::vector<std::string>(num_cameras));
  for (size_t r = 1; r < lines.size(); ++r) {
    const int line = lines[r].first;
    const std::vector<io::CsvField> f = io::SplitCsvLine(lines[r].second);
    Require(f.size() == header.size(),
            "expected " + std::to_string(header.size()) + " fields (as the header), got " +
                std::to_string(f.size()),
            list, line);
    const std::string& row_text = f[col["row"]].text;
    size_t used = 0;
    long row = -1;
    try {
      row = std::stol(row_text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    Require(used == row_text.size() && row >= 0 && row < static_cast<long>(poses.samples.size()),
            "column 'row': expected a row of motions.csv (0.." +
                std::to_string(poses.samples.size() - 1) + "), got '" + row_text + "'",
            list, line);
    const std::string& cam = f[col["camera"]].text;
    Require(camera_index.count(cam) > 0,
            "column 'camera': '" + cam + "' is not a camera of import.json", list, line);
    const std::string path = (fs::path(folder) / f[col["file"]].text).string();
    Require(fs::is_regular_file(path), "column 'file': no image '" + path + "'", list, line);
    files[row][camera_index[cam]] = path;
  }
  return TrackImages(poses, num_cameras, options, [&](int s, int c) { return files[s][c]; });
}

nlohmann::json TrackingSummary(const TrackedMarkers& tracked, const board::Board& board,
                               const std::string& board_file) {
  nlohmann::json views = nlohmann::json::array();
  std::map<std::string, int> reasons;
  int with_points = 0;
  for (const TrackedView& v : tracked.views) {
    views.push_back(
        {{"idx", v.sample},
         {"cam", v.camera},
         {"image", v.image},
         {"points", v.points},
         {"rejected", v.rejected.empty() ? nlohmann::json(nullptr) : nlohmann::json(v.rejected)}});
    if (v.rejected.empty()) {
      ++with_points;
    } else {
      ++reasons[v.rejected];
    }
  }
  nlohmann::json doc;
  doc["format"] = "vergence.tracking/1";
  doc["board"] = {{"file", board_file},
                  {"type", board::BoardTypeName(board.type)},
                  {"description", board::Describe(board)},
                  {"points", board.points.size()}};
  doc["images_read"] = tracked.images_read;
  doc["views"] = with_points;
  doc["rejected_views"] = static_cast<int>(tracked.views.size()) - with_points;
  doc["points"] = tracked.corners.size();
  doc["rejected"] = reasons;
  doc["per_view"] = std::move(views);
  return doc;
}

}  // namespace vergence::calibration
