#include "vergence/board/dictionary.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <opencv2/aruco.hpp>

#include "vergence/board/aruco.h"
#include "vergence/util/error.h"
#include "vergence/util/suggest.h"

namespace vergence::board {
namespace {

const std::map<std::string, cv::aruco::PREDEFINED_DICTIONARY_NAME>& ArucoNames() {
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

std::vector<std::string> AllNames() {
  std::vector<std::string> names = MarkerDictionaries();
  for (const std::string& f : TagFamilies()) names.push_back(f);
  return names;
}

}  // namespace

std::vector<std::string> MarkerDictionaries() {
  std::vector<std::string> names;
  for (const auto& [name, id] : ArucoNames()) names.push_back(name);
  return names;
}

std::vector<std::string> TagFamilies() { return {"tag36h11", "tag25h9"}; }

std::shared_ptr<apriltag_family_t> TagFamily(const std::string& name) {
  if (name == "tag36h11") return {tag36h11_create(), tag36h11_destroy};
  if (name == "tag25h9") return {tag25h9_create(), tag25h9_destroy};
  util::ParseChoice("dictionary", name, TagFamilies());
  return nullptr;
}

cv::Ptr<cv::aruco::Dictionary> ArucoDictionary(const std::string& name) {
  util::ParseChoice("dictionary", name, MarkerDictionaries());
  return cv::aruco::getPredefinedDictionary(ArucoNames().at(name));
}

int DictionarySize(const std::string& name) {
  util::ParseChoice("dictionary", name, AllNames());
  if (ArucoNames().count(name) > 0) return ArucoDictionary(name)->bytesList.rows;
  return static_cast<int>(TagFamily(name)->ncodes);
}

MarkerCells CellsOf(const std::string& dictionary, int id) {
  VERGENCE_CHECK(id >= 0 && id < DictionarySize(dictionary), "marker id out of the dictionary");
  MarkerCells cells;
  if (ArucoNames().count(dictionary) > 0) {
    const cv::Ptr<cv::aruco::Dictionary> dict = ArucoDictionary(dictionary);
    cells.side = dict->markerSize + 2;
    cv::Mat image;  // one pixel a cell, 0 = black
    dict->drawMarker(id, cells.side, image, 1);
    for (int r = 0; r < cells.side; ++r) {
      for (int c = 0; c < cells.side; ++c) cells.black.push_back(image.at<uint8_t>(r, c) < 128);
    }
    return cells;
  }
  const std::shared_ptr<apriltag_family_t> family = TagFamily(dictionary);
  // libapriltag's own drawing of the tag (image_u8_destroy is not exported by Debian's
  // libapriltag.so.3: the image and its pixels are two malloc'd blocks, freed here).
  std::unique_ptr<image_u8_t, void (*)(image_u8_t*)> image(apriltag_to_image(family.get(), id),
                                                           [](image_u8_t* im) {
                                                             std::free(im->buf);
                                                             std::free(im);
                                                           });
  cells.side = family->width_at_border;
  const int offset = (family->total_width - family->width_at_border) / 2;
  for (int r = 0; r < cells.side; ++r) {
    for (int c = 0; c < cells.side; ++c) {
      cells.black.push_back(image->buf[(r + offset) * image->stride + c + offset] < 128);
    }
  }
  return cells;
}

}  // namespace vergence::board
