#include "vergence/calibration/track_markers.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include "vergence/board/aruco.h"
#include "vergence/board/dictionary.h"
#include "vergence/calibration/board_detect.h"
#include "vergence/calibration/half_turn.h"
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

// A board's detection in one image, and the image's size.
struct BoardView {
  BoardDetection detection;
  int width = 0, height = 0;
};

// The board's points of every view into `out` (corners, detections), the order of the views a
// half turn leaves open decided first (half_turn.h): renumbered, or dropped with the reason.
void FinishBoardViews(const TrackMarkersOptions& options, std::vector<BoardView>* views,
                      TrackedMarkers* out) {
  const board::Board& b = *options.board;
  std::vector<size_t> open;
  std::vector<HalfTurnView> ambiguous;
  for (size_t v = 0; v < views->size(); ++v) {
    const BoardDetection& d = (*views)[v].detection;
    if (!d.half_turn || d.ids.empty()) continue;
    open.push_back(v);
    ambiguous.push_back({out->views[v].sample, out->views[v].camera, d.ids, d.pixels,
                         (*views)[v].width, (*views)[v].height});
  }
  if (!ambiguous.empty()) {
    const HalfTurnResult r = ResolveHalfTurns(b, out->log, ambiguous, options.half_turn);
    const std::vector<int> partner = HalfTurnPartners(b);
    out->half_turn =
        TrackedMarkers::HalfTurn{r.method, static_cast<int>(ambiguous.size()), r.turned, r.dropped};
    for (size_t k = 0; k < open.size(); ++k) {
      BoardDetection& d = (*views)[open[k]].detection;
      TrackedView& tv = out->views[open[k]];
      if (!r.views[k].rejected.empty()) {
        d.ids.clear();
        d.pixels.clear();
        tv.rejected = r.views[k].rejected;
        tv.points = 0;
        continue;
      }
      if (!r.views[k].turned) continue;
      std::vector<std::pair<int, Eigen::Vector2d>> turned;
      for (size_t j = 0; j < d.ids.size(); ++j) {
        turned.push_back({b.points[partner[b.PointIndex(d.ids[j])]].id, d.pixels[j]});
      }
      std::sort(turned.begin(), turned.end(),
                [](const auto& a, const auto& c) { return a.first < c.first; });
      for (size_t j = 0; j < turned.size(); ++j) {
        d.ids[j] = turned[j].first;
        d.pixels[j] = turned[j].second;
      }
    }
  }
  for (size_t v = 0; v < views->size(); ++v) {
    const BoardDetection& d = (*views)[v].detection;
    for (size_t k = 0; k < d.ids.size(); ++k) {
      out->corners.push_back(
          {out->views[v].sample, out->views[v].camera, d.ids[k], d.pixels[k], 0});
    }
    out->detections += d.ids.empty() ? 0 : 1;
  }
}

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
  std::vector<BoardView> board_views;  // with a board: per entry of out.views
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
        BoardDetectOptions detect;
        detect.keep_half_turn = board::HalfTurnSymmetric(*options.board);
        BoardDetection d = DetectBoard(*options.board, grey, detect, path);
        out.views.push_back(
            {static_cast<int>(s), c, path, static_cast<int>(d.ids.size()), d.rejected});
        board_views.push_back({std::move(d), grey.width, grey.height});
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
  if (options.board) FinishBoardViews(options, &board_views, &out);
  if (options.board && out.images_read > 0 && out.detections == 0) {
    std::map<std::string, int> reasons;
    for (const TrackedView& v : out.views) ++reasons[v.rejected];
    const auto most =
        std::max_element(reasons.begin(), reasons.end(),
                         [](const auto& a, const auto& b) { return a.second < b.second; });
    // Found, but in no order that the robot poses decide: the board file is right, the order
    // needs more (a rig estimate).
    if (out.half_turn && out.half_turn->views > 0 &&
        out.half_turn->dropped == out.half_turn->views) {
      std::map<std::string, int> unresolved;
      for (const TrackedView& v : out.views) {
        if (v.rejected.rfind("half-turn", 0) == 0) ++unresolved[v.rejected];
      }
      const auto why =
          std::max_element(unresolved.begin(), unresolved.end(),
                           [](const auto& a, const auto& b) { return a.second < b.second; });
      throw InputError(
          Parameter{"rig"},
          "the board was found in " + std::to_string(out.half_turn->views) + " of the " +
              std::to_string(out.images_read) +
              " images, but it looks the same turned by half a turn and the robot poses "
              "decide the order of none of them (" +
              std::to_string(why->second) + " of them: " + why->first +
              "): give a rig estimate with the board's pose on the tool (board_in_tool, as "
              "calibration with the board writes it) to predict each view's order");
    }
    throw InputError(Parameter{"board"},
                     "the board was found in none of the " + std::to_string(out.images_read) +
                         " images (" + std::to_string(most->second) + " of them: " + most->first +
                         "): expected " + board::Describe(*options.board) +
                         " (is it the board in the images: type, size, dictionary, first id?)");
  }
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

RecordingTables ParseRecordingTables(const std::string& import_json,
                                     const std::string& import_where, const std::string& images_csv,
                                     const std::string& images_where, size_t num_samples) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(import_json);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(import_where + ": not JSON (" + e.what() + ")");
  }
  Require(doc.is_object() && doc.contains("format") && doc["format"] == "vergence.import/1" &&
              doc.contains("cameras") && doc["cameras"].is_array(),
          "expected a vergence.import/1 document with a 'cameras' array", import_where);
  RecordingTables out;
  std::map<std::string, int> camera_index;
  for (const auto& cam : doc["cameras"]) {
    Require(cam.is_object() && cam.contains("name") && cam["name"].is_string(),
            "cameras: expected objects with a 'name'", import_where);
    const std::string name = cam["name"].get<std::string>();
    Require(camera_index.count(name) == 0, "cameras: '" + name + "' is listed twice", import_where);
    camera_index[name] = static_cast<int>(out.cameras.size());
    out.cameras.push_back(name);
  }
  Require(!out.cameras.empty(), "cameras: expected at least one camera", import_where);
  // images.csv: row,camera,t,file.
  const auto lines = io::CsvContentLines(images_csv);
  Require(!lines.empty(), "empty file (expected the header row,camera,t,file)", images_where);
  std::map<std::string, int> col;
  const std::vector<io::CsvField> header = io::SplitCsvLine(lines.front().second);
  for (size_t i = 0; i < header.size(); ++i) col[header[i].text] = static_cast<int>(i);
  for (const char* name : {"row", "camera", "file"}) {
    Require(col.count(name) > 0, std::string("missing required column '") + name + "'",
            images_where, lines.front().first);
  }
  for (size_t r = 1; r < lines.size(); ++r) {
    const int line = lines[r].first;
    const std::vector<io::CsvField> f = io::SplitCsvLine(lines[r].second);
    Require(f.size() == header.size(),
            "expected " + std::to_string(header.size()) + " fields (as the header), got " +
                std::to_string(f.size()),
            images_where, line);
    const std::string& row_text = f[col["row"]].text;
    size_t used = 0;
    long row = -1;
    try {
      row = std::stol(row_text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    Require(num_samples > 0 && used == row_text.size() && !row_text.empty() &&
                std::isdigit(static_cast<unsigned char>(row_text[0])) && row >= 0 &&
                row < static_cast<long>(num_samples),
            "column 'row': expected a row of motions.csv (0.." +
                std::to_string(static_cast<long>(num_samples) - 1) + "), got '" + row_text + "'",
            images_where, line);
    const std::string& cam = f[col["camera"]].text;
    Require(camera_index.count(cam) > 0,
            "column 'camera': '" + cam + "' is not a camera of import.json", images_where, line);
    const std::string& file = f[col["file"]].text;
    const std::filesystem::path rel(file);
    Require(!file.empty() && rel.is_relative() &&
                std::none_of(rel.begin(), rel.end(), [](const auto& p) { return p == ".."; }),
            "column 'file': expected an image file relative to the folder (not absolute, no "
            "'..'), got '" +
                file + "'",
            images_where, line);
    out.images.push_back({static_cast<int>(row), camera_index[cam], line, file});
  }
  return out;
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
  io::MotionReadOptions ro;
  ro.require_pixels = false;
  const io::MotionLog poses = io::ReadMotions((fs::path(folder) / "motions.csv").string(), ro);
  const std::string list = (fs::path(folder) / "images.csv").string();
  const RecordingTables tables =
      ParseRecordingTables(ReadFile(report), report, ReadFile(list), list, poses.samples.size());
  const int num_cameras = static_cast<int>(tables.cameras.size());
  std::vector<std::vector<std::string>> files(poses.samples.size(),
                                              std::vector<std::string>(num_cameras));
  for (const RecordingImage& im : tables.images) {
    const std::string path = (fs::path(folder) / im.file).string();
    Require(fs::is_regular_file(path), "column 'file': no image '" + path + "'", list, im.line);
    files[im.sample][im.camera] = path;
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
  // A board that a half turn maps onto itself: how its views' orders were decided.
  if (tracked.half_turn) {
    doc["half_turn"] = {{"method", tracked.half_turn->method},
                        {"views", tracked.half_turn->views},
                        {"renumbered", tracked.half_turn->renumbered},
                        {"dropped", tracked.half_turn->dropped}};
  } else {
    doc["half_turn"] = nullptr;
  }
  doc["per_view"] = std::move(views);
  return doc;
}

}  // namespace vergence::calibration
