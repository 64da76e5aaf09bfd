#include "vergence/recording/image_out.h"

#include <cctype>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "vergence/imaging/image_file.h"
#include "vergence/util/error.h"
#include "vergence/util/suggest.h"

namespace vergence::recording {
namespace {

struct Layout {
  const char* name;
  int channels;    // in the message
  int bytes;       // per sample
  bool swap_rb;    // BGR(A) in the message: written as RGB(A)
  int bayer_code;  // cv::COLOR_Bayer*2RGB, or -1
};

const std::vector<Layout>& Layouts() {
  // ROS names the Bayer pattern by its first two rows' first pixels (rggb: R G / G B); OpenCV
  // names it by the second row's second and third pixels, so ROS rggb is OpenCV's BG (as
  // cv_bridge maps them).
  static const std::vector<Layout> layouts = {
      {"mono8", 1, 1, false, -1},
      {"8UC1", 1, 1, false, -1},
      {"mono16", 1, 2, false, -1},
      {"16UC1", 1, 2, false, -1},
      {"rgb8", 3, 1, false, -1},
      {"bgr8", 3, 1, true, -1},
      {"rgba8", 4, 1, false, -1},
      {"bgra8", 4, 1, true, -1},
      {"rgb16", 3, 2, false, -1},
      {"bgr16", 3, 2, true, -1},
      {"rgba16", 4, 2, false, -1},
      {"bgra16", 4, 2, true, -1},
      {"bayer_rggb8", 1, 1, false, cv::COLOR_BayerBG2RGB},
      {"bayer_bggr8", 1, 1, false, cv::COLOR_BayerRG2RGB},
      {"bayer_gbrg8", 1, 1, false, cv::COLOR_BayerGR2RGB},
      {"bayer_grbg8", 1, 1, false, cv::COLOR_BayerGB2RGB},
      {"bayer_rggb16", 1, 2, false, cv::COLOR_BayerBG2RGB},
      {"bayer_bggr16", 1, 2, false, cv::COLOR_BayerRG2RGB},
      {"bayer_gbrg16", 1, 2, false, cv::COLOR_BayerGR2RGB},
      {"bayer_grbg16", 1, 2, false, cv::COLOR_BayerGB2RGB},
  };
  return layouts;
}

bool HostIsLittleEndian() {
  const std::uint16_t one = 1;
  std::uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

}  // namespace

std::vector<std::string> RawImageEncodings() {
  std::vector<std::string> out;
  for (const Layout& l : Layouts()) out.push_back(l.name);
  return out;
}

std::vector<std::uint8_t> RawImageToPng(const Image& image, const std::string& where) {
  const std::vector<std::string> names = RawImageEncodings();
  const Layout* layout = nullptr;
  for (const Layout& l : Layouts()) {
    if (image.encoding == l.name) layout = &l;
  }
  if (layout == nullptr) {
    throw InputError(where + ": unknown image encoding '" + image.encoding + "': expected " +
                     util::OneOf(names) + util::DidYouMean(image.encoding, names));
  }
  Require(
      image.width > 0 && image.height > 0,
      "an empty image (" + std::to_string(image.width) + " x " + std::to_string(image.height) + ")",
      where);
  const size_t row = static_cast<size_t>(image.width) * layout->channels * layout->bytes;
  Require(image.step >= row,
          "step " + std::to_string(image.step) + " is shorter than a row of " +
              std::to_string(image.width) + " " + image.encoding + " pixels (" +
              std::to_string(row) + " bytes)",
          where);
  const size_t need = static_cast<size_t>(image.step) * (image.height - 1) + row;
  Require(image.data.size() >= need,
          "expected at least " + std::to_string(need) + " bytes of pixels (step " +
              std::to_string(image.step) + " x height " + std::to_string(image.height) + "), got " +
              std::to_string(image.data.size()),
          where);
  // Packed rows in the host's byte order, channels as the PNG stores them.
  const int w = static_cast<int>(image.width), h = static_cast<int>(image.height);
  const int type = CV_MAKETYPE(layout->bytes == 1 ? CV_8U : CV_16U, layout->channels);
  cv::Mat packed(h, w, type);
  for (int y = 0; y < h; ++y) {
    std::memcpy(packed.ptr(y), image.data.data() + static_cast<size_t>(y) * image.step, row);
  }
  if (layout->bytes == 2 && image.big_endian == HostIsLittleEndian()) {
    for (int y = 0; y < h; ++y) {
      std::uint8_t* p = packed.ptr(y);
      for (size_t i = 0; i + 1 < row; i += 2) std::swap(p[i], p[i + 1]);
    }
  }
  cv::Mat out = packed;
  if (layout->bayer_code >= 0) {
    cv::cvtColor(packed, out, layout->bayer_code);
  } else if (layout->swap_rb) {
    cv::cvtColor(packed, out, layout->channels == 3 ? cv::COLOR_BGR2RGB : cv::COLOR_BGRA2RGBA);
  }
  return imaging::EncodePngSamples(out.data, out.cols, out.rows, out.channels(),
                                   8 * static_cast<int>(out.elemSize1()), out.step[0]);
}

std::string CompressedImageExtension(const CompressedImage& image, const std::string& where) {
  const std::string_view d = image.data;
  static const char kPng[] = "\x89PNG\r\n\x1a\n";
  if (d.size() >= 8 && d.substr(0, 8) == std::string_view(kPng, 8)) return "png";
  if (d.size() >= 3 && static_cast<unsigned char>(d[0]) == 0xFF &&
      static_cast<unsigned char>(d[1]) == 0xD8 && static_cast<unsigned char>(d[2]) == 0xFF) {
    return "jpg";
  }
  throw InputError(where + ": expected a PNG or JPEG compressed image, got " +
                   std::to_string(d.size()) + " bytes that start with neither signature (format '" +
                   image.format + "')");
}

}  // namespace vergence::recording
