#include "vergence/recording/image_folder.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>

#include "vergence/io/csv.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"

namespace vergence::recording {
namespace fs = std::filesystem;
namespace {

constexpr std::int64_t kMaxSeconds = 9200000000LL;

// The header's columns by name; `required` must all be there.
std::map<std::string, int> Columns(const std::vector<std::pair<int, std::string>>& lines,
                                   const std::string& source,
                                   const std::vector<std::string>& required) {
  Require(
      !lines.empty(),
      "empty file (expected a header row: " +
          [&] {
            std::string h;
            for (const std::string& r : required) h += (h.empty() ? "" : ",") + r;
            return h;
          }() +
          ")",
      source);
  std::map<std::string, int> cols;
  const std::vector<io::CsvField> header = io::SplitCsvLine(lines.front().second);
  for (size_t i = 0; i < header.size(); ++i) {
    const std::string& name = header[i].text;
    Require(cols.count(name) == 0, "duplicate column name '" + name + "'", source,
            lines.front().first);
    cols[name] = static_cast<int>(i);
  }
  for (const std::string& r : required) {
    Require(cols.count(r) > 0, "missing required column '" + r + "'", source, lines.front().first);
  }
  return cols;
}

[[noreturn]] void Fail(const std::string& source, int line, const io::CsvField& f,
                       const std::string& name, const std::string& what) {
  throw InputError(source + ":" + std::to_string(line) + ":" + std::to_string(f.column) +
                   ": column '" + name + "': " + what);
}

double Number(const std::string& source, int line, const io::CsvField& f, const std::string& name) {
  double v = 0;
  const char* b = f.text.data();
  const char* e = b + f.text.size();
  if (b != e && *b == '+') ++b;
  const auto [ptr, ec] = std::from_chars(b, e, v);
  if (f.text.empty() || ec != std::errc() || ptr != e) {
    Fail(source, line, f, name,
         f.text.empty() ? "expected a number, the field is empty"
                        : "expected a number, got '" + f.text + "'");
  }
  if (!std::isfinite(v))
    Fail(source, line, f, name, "expected a finite number, got '" + f.text + "'");
  return v;
}

std::int64_t Seconds(const std::string& source, int line, const io::CsvField& f,
                     const std::string& name) {
  std::int64_t ns = 0;
  if (!ParseSecondsToNs(f.text, &ns)) {
    Fail(source, line, f, name,
         "expected a time in seconds (a decimal number within +-9.2e9), got '" + f.text + "'");
  }
  return ns;
}

}  // namespace

bool ParseSecondsToNs(const std::string& text, std::int64_t* ns) {
  if (text.empty()) return false;
  if (text.find_first_of("eE") != std::string::npos) {
    double v = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(v) ||
        std::abs(v) >= static_cast<double>(kMaxSeconds)) {
      return false;
    }
    *ns = std::llround(v * 1e9);
    return true;
  }
  size_t i = 0;
  bool negative = false;
  if (text[i] == '+' || text[i] == '-') negative = text[i++] == '-';
  std::int64_t whole = 0;
  size_t digits = 0;
  for (; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i, ++digits) {
    whole = whole * 10 + (text[i] - '0');
    if (whole >= kMaxSeconds) return false;
  }
  std::int64_t frac = 0;
  size_t frac_digits = 0;
  bool round_up = false;
  if (i < text.size() && text[i] == '.') {
    ++i;
    for (; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); ++i) {
      if (frac_digits < 9) {
        frac = frac * 10 + (text[i] - '0');
      } else if (frac_digits == 9) {
        round_up = text[i] >= '5';
      }
      ++frac_digits;
    }
  }
  if (i != text.size() || digits + frac_digits == 0) return false;
  for (size_t k = std::min<size_t>(frac_digits, 9); k < 9; ++k) frac *= 10;
  std::int64_t v = whole * 1000000000LL + frac + (round_up ? 1 : 0);
  *ns = negative ? -v : v;
  return true;
}

namespace {

// The fields of a data row, which has as many as the header (`width`).
std::vector<io::CsvField> RowFields(const std::string& text, size_t width,
                                    const std::string& source, int line) {
  std::vector<io::CsvField> f = io::SplitCsvLine(text);
  Require(f.size() == width,
          "expected " + std::to_string(width) + " fields (as the header), got " +
              std::to_string(f.size()),
          source, line);
  return f;
}

}  // namespace

std::vector<FolderPose> ParseFolderPoses(const std::string& text, const std::string& source) {
  const auto lines = io::CsvContentLines(text);
  static const std::vector<std::string> kNames = {"t", "x", "y", "z", "qw", "qx", "qy", "qz"};
  const std::map<std::string, int> cols = Columns(lines, source, kNames);
  const size_t width = io::SplitCsvLine(lines.front().second).size();
  std::vector<FolderPose> out;
  for (size_t r = 1; r < lines.size(); ++r) {
    const int line = lines[r].first;
    const std::vector<io::CsvField> f = RowFields(lines[r].second, width, source, line);
    FolderPose p;
    p.line = line;
    p.t_ns = Seconds(source, line, f[cols.at("t")], "t");
    double v[7];
    for (int k = 0; k < 7; ++k) {
      v[k] = Number(source, line, f[cols.at(kNames[k + 1])], kNames[k + 1]);
    }
    p.pose.translation = Eigen::Vector3d(v[0], v[1], v[2]);
    p.pose.rotation = Eigen::Quaterniond(v[3], v[4], v[5], v[6]);
    const double norm = p.pose.rotation.norm();
    if (std::abs(norm - 1.0) > 1e-3) {
      Fail(source, line, f[cols.at("qw")], "qw",
           "expected a unit quaternion qw,qx,qy,qz (norm within 1e-3), got a norm of " +
               std::to_string(norm));
    }
    p.pose.rotation.normalize();
    if (!out.empty() && p.t_ns < out.back().t_ns) {
      Fail(source, line, f[cols.at("t")], "t",
           "stamps go backwards: " + f[cols.at("t")].text + " s after line " +
               std::to_string(out.back().line) + " (expected non-decreasing times)");
    }
    out.push_back(p);
  }
  Require(!out.empty(), "no poses (expected one row per pose after the header)", source);
  return out;
}

std::vector<FolderImage> ParseFolderImages(const std::string& text, const std::string& source,
                                           const std::string& folder) {
  const auto lines = io::CsvContentLines(text);
  const std::map<std::string, int> cols = Columns(lines, source, {"t", "camera", "file"});
  const size_t width = io::SplitCsvLine(lines.front().second).size();
  std::vector<FolderImage> out;
  for (size_t r = 1; r < lines.size(); ++r) {
    const int line = lines[r].first;
    const std::vector<io::CsvField> f = RowFields(lines[r].second, width, source, line);
    FolderImage im;
    im.t_ns = Seconds(source, line, f[cols.at("t")], "t");
    im.camera = f[cols.at("camera")].text;
    if (im.camera.empty() || im.camera.find_first_of("/\\") != std::string::npos ||
        im.camera == "." || im.camera == "..") {
      Fail(source, line, f[cols.at("camera")], "camera",
           "expected a camera name (not empty, no '/'), got '" + im.camera + "'");
    }
    const std::string& file = f[cols.at("file")].text;
    if (file.empty()) Fail(source, line, f[cols.at("file")], "file", "expected a file name");
    // The file is relative to the folder: an absolute path (which fs::path's / would take
    // as it is) would name a file outside the recording.
    if (fs::path(file).has_root_path()) {
      Fail(source, line, f[cols.at("file")], "file",
           "expected a file relative to the folder, got the absolute path '" + file + "'");
    }
    im.path = (fs::path(folder) / file).string();
    im.where = source + ":" + std::to_string(line);
    out.push_back(im);
  }
  Require(!out.empty(), "no images (expected one row per image after the header)", source);
  return out;
}

bool IsImageFolder(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::is_regular_file(fs::path(path) / "poses.csv", ec) &&
         !fs::exists(fs::path(path) / "metadata.yaml", ec);
}

ImageFolder ReadImageFolder(const std::string& path) {
  ImageFolder out;
  const std::string poses = (fs::path(path) / "poses.csv").string();
  out.poses = ParseFolderPoses(ReadFile(poses), poses);
  const std::string list = (fs::path(path) / "images.csv").string();
  if (fs::is_regular_file(list)) {
    out.images = ParseFolderImages(ReadFile(list), list, path);
    for (const FolderImage& im : out.images) {
      Require(fs::is_regular_file(im.path), "the image file '" + im.path + "' does not exist",
              im.where);
    }
  } else {
    std::vector<fs::path> dirs;
    for (const auto& entry : fs::directory_iterator(path)) {
      if (entry.is_directory()) dirs.push_back(entry.path());
    }
    std::sort(dirs.begin(), dirs.end());
    for (const fs::path& dir : dirs) {
      std::vector<FolderImage> cam;
      for (const auto& entry : fs::directory_iterator(dir)) {
        if (!entry.is_regular_file()) continue;
        const std::string ext = entry.path().extension().string();
        if (ext != ".png" && ext != ".jpg" && ext != ".jpeg" && ext != ".PNG" && ext != ".JPG") {
          continue;
        }
        const std::string stem = entry.path().stem().string();
        Require(!stem.empty() && stem.size() <= 19 &&
                    stem.find_first_not_of("0123456789") == std::string::npos,
                "expected an image named by its stamp in nanoseconds (digits only, e.g. "
                "1700000000123456789.png), got '" +
                    entry.path().filename().string() + "'",
                entry.path().string());
        FolderImage im;
        im.t_ns = std::stoll(stem);
        im.camera = dir.filename().string();
        im.path = entry.path().string();
        im.where = im.path;
        cam.push_back(im);
      }
      std::sort(cam.begin(), cam.end(),
                [](const FolderImage& a, const FolderImage& b) { return a.t_ns < b.t_ns; });
      out.images.insert(out.images.end(), cam.begin(), cam.end());
    }
    Require(!out.images.empty(),
            "no images: expected images.csv (t,camera,file) or a folder per camera of images "
            "named by their stamps in nanoseconds",
            path);
  }
  std::stable_sort(out.images.begin(), out.images.end(),
                   [](const FolderImage& a, const FolderImage& b) {
                     return a.camera != b.camera ? a.camera < b.camera : a.t_ns < b.t_ns;
                   });
  for (const FolderImage& im : out.images) {
    if (out.cameras.empty() || out.cameras.back() != im.camera) out.cameras.push_back(im.camera);
  }
  return out;
}

}  // namespace vergence::recording
