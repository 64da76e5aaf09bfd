// Fuzz target: the tables of an imported recording folder as `track-markers --recording` reads
// them (calibration::ParseRecordingTables: import.json's cameras and images.csv's rows), the
// input split at its first NUL byte into the two texts, for a motions.csv of 1..64 rows (from
// the last byte). An accepted folder has distinct camera names, and every image a row inside
// the log, a listed camera, a relative file with no ".." and its line; written back (import.json
// with the names, images.csv as row,camera,t,file: its fields are split at commas and trimmed,
// so they hold neither) it parses to the same tables.
#include <nlohmann/json.hpp>

#include "fuzz_common.h"
#include "vergence/calibration/track_markers.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const size_t samples = 1 + data[size - 1] % 64;
  const std::string text = vergence::fuzz::Text(data, size - 1);
  const size_t nul = text.find('\0');
  const std::string import_json = text.substr(0, nul);
  const std::string images_csv = nul == std::string::npos ? std::string() : text.substr(nul + 1);
  vergence::fuzz::RunParser([&] {
    const vergence::calibration::RecordingTables t = vergence::calibration::ParseRecordingTables(
        import_json, "import.json", images_csv, "images.csv", samples);
    FUZZ_CHECK(!t.cameras.empty(), "no camera accepted");
    nlohmann::json doc = {{"format", "vergence.import/1"}, {"cameras", nlohmann::json::array()}};
    for (size_t i = 0; i < t.cameras.size(); ++i) {
      for (size_t j = 0; j < i; ++j) FUZZ_CHECK(t.cameras[i] != t.cameras[j], "a camera twice");
      doc["cameras"].push_back({{"name", t.cameras[i]}});
    }
    std::string csv = "row,camera,t,file\n";
    for (const auto& im : t.images) {
      FUZZ_CHECK(im.sample >= 0 && im.sample < static_cast<int>(samples), "a row outside");
      FUZZ_CHECK(im.camera >= 0 && im.camera < static_cast<int>(t.cameras.size()), "a camera");
      FUZZ_CHECK(!im.file.empty() && im.file[0] != '/', "an absolute file");
      FUZZ_CHECK(im.line >= 2, "an image without its line");
      csv += std::to_string(im.sample) + "," + t.cameras[im.camera] + ",0," + im.file + "\n";
    }
    vergence::calibration::RecordingTables again;
    try {
      again = vergence::calibration::ParseRecordingTables(doc.dump(), "rewritten import.json", csv,
                                                          "rewritten images.csv", samples);
    } catch (const vergence::InputError& e) {
      FUZZ_CHECK(false, std::string("the rewritten tables are rejected: ") + e.what());
    }
    FUZZ_CHECK(again.cameras == t.cameras, "cameras changed");
    FUZZ_CHECK(again.images.size() == t.images.size(), "image count changed");
    for (size_t i = 0; i < t.images.size(); ++i) {
      FUZZ_CHECK(again.images[i].sample == t.images[i].sample &&
                     again.images[i].camera == t.images[i].camera &&
                     again.images[i].file == t.images[i].file,
                 "image " + std::to_string(i) + " changed");
    }
  });
  return 0;
}
