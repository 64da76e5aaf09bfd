#include "vergence/recording/import_folder.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "vergence/io/csv.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"

namespace vergence::recording {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

void CheckDestination(const std::string& dest) {
  std::error_code ec;
  if (!fs::exists(dest, ec)) {
    const fs::path parent = fs::absolute(dest).parent_path();
    Require(fs::is_directory(parent, ec), "the folder that would hold the output does not exist",
            parent.string());
    return;
  }
  Require(fs::is_directory(dest, ec), "the output exists and is not a folder", dest);
  if (fs::is_empty(dest, ec)) return;
  const fs::path report = fs::path(dest) / "import.json";
  bool previous = false;
  if (fs::is_regular_file(report, ec)) {
    try {
      const json doc = json::parse(ReadFile(report.string()));
      previous = doc.is_object() && doc.value("format", "") == kImportFormat;
    } catch (const std::exception&) {
      previous = false;
    }
  }
  Require(previous,
          "the output folder exists and is neither empty nor a previous import (no import.json "
          "of format vergence.import/1): refusing to replace it",
          dest);
}

void AppendSeconds(std::string* out, std::int64_t ns) {
  // Exact: integer seconds and nine decimals.
  if (ns < 0) {
    *out += '-';
    ns = -ns;
  }
  char frac[16];
  std::snprintf(frac, sizeof frac, ".%09lld", static_cast<long long>(ns % 1000000000LL));
  *out += std::to_string(ns / 1000000000LL) + frac;
}

void AppendPose(std::string* out, const RigidPose& p) {
  const Eigen::Quaterniond q =
      p.rotation.w() < 0 ? Eigen::Quaterniond(-p.rotation.coeffs()) : p.rotation;
  const double v[7] = {
      p.translation.x(), p.translation.y(), p.translation.z(), q.w(), q.x(), q.y(), q.z()};
  for (double x : v) {
    *out += ',';
    io::AppendFixed(out, x, 12);
  }
}

}  // namespace

ImportFolderWriter::ImportFolderWriter(const std::string& dest) : dest_(dest) {
  CheckDestination(dest_);
  path_ = TemporaryPathFor(dest_);
  std::error_code ec;
  fs::create_directories(fs::path(path_) / "images", ec);
  Require(!ec, "cannot create a folder beside the output folder (" + ec.message() + ")", path_);
}

ImportFolderWriter::~ImportFolderWriter() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
}

std::string ImportFolderWriter::operator/(const std::string& rel) const {
  return (fs::path(path_) / rel).string();
}

std::string ImportFolderWriter::ImageFile(const std::string& camera, size_t row,
                                          const std::string& ext) {
  char num[24];
  std::snprintf(num, sizeof num, "%06zu", row);
  return "images/" + camera + "/" + num + "." + ext;
}

void ImportFolderWriter::WriteFile(const std::string& rel, std::string_view bytes) const {
  const fs::path path = fs::path(path_) / rel;
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  Require(!ec, "cannot create a folder (" + ec.message() + ")", path.parent_path().string());
  WriteFileAtomic(path.string(), bytes);
}

void ImportFolderWriter::WriteMotions(const std::string& source, const std::string& base_frame,
                                      const std::vector<std::string>& cameras,
                                      const std::vector<FolderRow>& rows,
                                      const std::vector<RowImage>& images,
                                      std::int64_t origin_ns) const {
  const int n_cams = static_cast<int>(cameras.size());
  std::string motions = "# vergence.motions/1 " + source + ": the tool pose in '" + base_frame +
                        "' at each image stamp, t from " + std::to_string(origin_ns) +
                        " ns; pixels empty (to be tracked); cameras";
  for (int k = 0; k < n_cams; ++k) motions += " " + std::to_string(k + 1) + "=" + cameras[k];
  motions += "\nt,x,y,z,qw,qx,qy,qz";
  for (int k = 1; k <= n_cams; ++k) motions += ",u" + std::to_string(k) + ",v" + std::to_string(k);
  motions += "\n";
  for (const FolderRow& r : rows) {
    AppendSeconds(&motions, r.t_ns - origin_ns);
    AppendPose(&motions, r.pose);
    for (int k = 0; k < n_cams; ++k) motions += ",,";
    motions += "\n";
  }
  std::string list = "row,camera,t,file\n";
  for (const RowImage& im : images) {
    VERGENCE_CHECK(im.camera >= 0 && im.camera < n_cams, "an image of a camera of the folder");
    list += std::to_string(im.row) + "," + cameras[im.camera] + ",";
    AppendSeconds(&list, im.t_ns - origin_ns);
    list += "," + im.file + "\n";
  }
  WriteFile("motions.csv", motions);
  WriteFile("images.csv", list);
}

void ImportFolderWriter::WriteRobot(const std::vector<FolderRow>& samples,
                                    std::int64_t origin_ns) const {
  std::string robot = "t,x,y,z,qw,qx,qy,qz\n";
  for (const FolderRow& s : samples) {
    AppendSeconds(&robot, s.t_ns - origin_ns);
    AppendPose(&robot, s.pose);
    robot += "\n";
  }
  WriteFile("robot.csv", robot);
}

void ImportFolderWriter::WriteIntrinsics(const json& cameras) const {
  const json rig = {{"format", "vergence.rig/1"}, {"units", "m"}, {"cameras", cameras}};
  WriteFile("intrinsics.json", rig.dump(1) + "\n");
}

void ImportFolderWriter::Commit(const json& report) {
  VERGENCE_CHECK(report.value("format", "") == kImportFormat, "import.json is vergence.import/1");
  WriteFile("import.json", report.dump(1) + "\n");
  std::error_code ec;
  if (fs::exists(dest_, ec)) {
    // Checked when the writer was made; removed now (an empty folder or a previous import).
    const std::string old = TemporaryPathFor(dest_);
    fs::rename(dest_, old, ec);
    Require(!ec, "cannot move the previous import aside (" + ec.message() + ")", dest_);
    fs::rename(path_, dest_, ec);
    if (ec) {
      fs::rename(old, dest_);
      throw InputError(dest_ + ": cannot rename the imported folder into place (" + ec.message() +
                       ")");
    }
    fs::remove_all(old, ec);
  } else {
    fs::rename(path_, dest_, ec);
    Require(!ec, "cannot rename the imported folder into place (" + ec.message() + ")", dest_);
  }
  committed_ = true;
}

json WriteFolderRecording(
    const std::string& dest, const FolderRecording& rec,
    const std::function<std::vector<std::uint8_t>(int row, int camera, std::string* ext)>& image) {
  Require(!rec.rows.empty(), "a recording folder needs at least one row", dest);
  Require(!rec.cameras.empty(), "a recording folder needs at least one camera", dest);
  for (size_t c = 0; c < rec.cameras.size(); ++c) {
    const std::string& name = rec.cameras[c];
    Require(!name.empty() && name.find_first_of("/\\") == std::string::npos && name != "." &&
                name != "..",
            Param("cameras") + ": camera '" + name +
                "': expected a name that can be a folder's (its images' folder)",
            dest);
    for (size_t d = 0; d < c; ++d) {
      Require(rec.cameras[d] != name, Param("cameras") + ": '" + name + "' is named twice", dest);
    }
  }
  for (size_t r = 1; r < rec.rows.size(); ++r) {
    Require(rec.rows[r].t_ns > rec.rows[r - 1].t_ns,
            "row " + std::to_string(r) + ": stamps must increase", dest);
  }
  ImportFolderWriter folder(dest);
  const int n_cams = static_cast<int>(rec.cameras.size());
  std::vector<RowImage> images;
  std::vector<int> kept(n_cams, 0);
  for (size_t r = 0; r < rec.rows.size(); ++r) {
    for (int c = 0; c < n_cams; ++c) {
      std::string ext;
      const std::vector<std::uint8_t> bytes = image(static_cast<int>(r), c, &ext);
      if (bytes.empty()) continue;
      const std::string file = ImportFolderWriter::ImageFile(rec.cameras[c], r, ext);
      folder.WriteFile(file,
                       std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
      images.push_back({static_cast<int>(r), c, rec.rows[r].t_ns, file});
      ++kept[c];
    }
  }
  const int n_images = static_cast<int>(images.size());
  Require(n_images > 0, "a recording folder needs at least one image", dest);
  const std::int64_t origin = rec.rows.front().t_ns;
  folder.WriteMotions(rec.source, rec.base_frame, rec.cameras, rec.rows, images, origin);
  folder.WriteRobot(rec.rows, origin);
  const bool intrinsics = !rec.intrinsics.is_null();
  if (intrinsics) folder.WriteIntrinsics(rec.intrinsics);
  auto seconds = [&](std::int64_t t) { return 1e-9 * static_cast<double>(t - origin); };
  double largest_gap = 0;
  for (size_t r = 1; r < rec.rows.size(); ++r) {
    largest_gap = std::max(largest_gap, seconds(rec.rows[r].t_ns) - seconds(rec.rows[r - 1].t_ns));
  }
  json topics = json::array(), cams = json::array();
  topics.push_back({{"name", rec.robot_source},
                    {"type", "poses"},
                    {"messages", rec.rows.size()},
                    {"use", "pose"}});
  for (int c = 0; c < n_cams; ++c) {
    topics.push_back(
        {{"name", rec.cameras[c]}, {"type", "images"}, {"messages", kept[c]}, {"use", "image"}});
    cams.push_back({{"name", rec.cameras[c]},
                    {"column", c + 1},
                    {"image_topic", rec.cameras[c]},
                    {"info_topic", nullptr},
                    {"intrinsics", intrinsics},
                    {"images_read", kept[c]},
                    {"images_kept", kept[c]},
                    {"dropped",
                     {{"outside_window", 0},
                      {"every", 0},
                      {"outside_robot_data", 0},
                      {"beyond_max_tf_gap", 0}}},
                    {"log_time_minus_stamp_s", nullptr}});
  }
  const double last = seconds(rec.rows.back().t_ns);
  const json report = {
      {"format", kImportFormat},
      {"input", {{"path", rec.input}, {"kind", rec.kind}}},
      {"robot",
       {{"source", rec.robot_source},
        {"base_frame", rec.base_frame},
        {"tool_frame", rec.tool_frame},
        {"path", {rec.base_frame, rec.tool_frame}},
        {"samples", rec.rows.size()},
        {"largest_gap_s", largest_gap},
        {"largest_gap_used_s", 0.0},
        {"max_tf_gap_s", 0.0}}},
      {"time",
       {{"origin_ns", origin},
        {"first_message_s", 0.0},
        {"first_image_s", 0.0},
        {"last_image_s", last},
        {"robot_first_s", 0.0},
        {"robot_last_s", last},
        {"group_tolerance_s", 0.0}}},
      {"options",
       {{"start_s", nullptr}, {"end_s", nullptr}, {"every", 1}, {"allow_truncated", false}}},
      {"topics", topics},
      {"ignored_topics", json::array()},
      {"cameras", cams},
      {"rows", rec.rows.size()},
      {"images_kept", n_images},
      {"images_dropped", 0},
      {"intrinsics", intrinsics ? json("intrinsics.json") : json(nullptr)},
      {"cameras_without_camera_info", intrinsics ? json::array() : json(rec.cameras)},
      {"notices", json::array()}};
  folder.Commit(report);
  return report;
}

}  // namespace vergence::recording
