// PNG and JPEG through libpng/libjpeg (imaging/image_file.h) against OpenCV's own codecs
// (opencv_imgcodecs, linked by this test only): the recorded JPEGs decode to the same pixels
// as cv::imread gave the calibration before, and PNGs pass both ways.
#include "vergence/imaging/image_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "testing/input_error.h"
#include "testing/shell.h"

namespace vergence::imaging {
namespace {

namespace fs = std::filesystem;

cv::Mat AsMat(Image& im) {
  return cv::Mat(im.height, im.width, im.channels == 1 ? CV_8UC1 : CV_8UC3, im.pixels.data());
}

Image RandomImage(int w, int h, int channels, uint32_t seed) {
  std::mt19937 rng(seed);
  Image im{w, h, channels, {}};
  im.pixels.resize(static_cast<size_t>(w) * h * channels);
  for (uint8_t& p : im.pixels) p = static_cast<uint8_t>(rng() & 0xFF);
  return im;
}

std::vector<fs::path> RecordedImages() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(fs::path(VERGENCE_SOURCE_DIR) / "data/real/images")) {
    if (e.path().extension() == ".jpg") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The InputError's message names the file (`name`) and what is wrong (`what`).
void ExpectNamed(const std::function<void()>& fn, const std::string& name,
                 const std::string& what) {
  const std::string m = testing::InputErrorMessage(fn);
  EXPECT_NE(m.find(name), std::string::npos) << m;
  EXPECT_NE(m.find(what), std::string::npos) << m;
}

TEST(ImageFile, RecordedJpegsDecodeToOpenCvsPixels) {
  const std::vector<fs::path> images = RecordedImages();
  ASSERT_GE(images.size(), 60u);
  for (const fs::path& p : images) {
    SCOPED_TRACE(p.string());
    Image grey = ReadImage(p.string(), 1);
    const cv::Mat ref_grey = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
    ASSERT_EQ(grey.width, ref_grey.cols);
    ASSERT_EQ(grey.height, ref_grey.rows);
    EXPECT_EQ(cv::norm(AsMat(grey), ref_grey, cv::NORM_INF), 0);
    Image rgb = ReadImage(p.string(), 3);
    cv::Mat ref_bgr = cv::imread(p.string(), cv::IMREAD_COLOR), ref_rgb;
    cv::cvtColor(ref_bgr, ref_rgb, cv::COLOR_BGR2RGB);
    EXPECT_EQ(cv::norm(AsMat(rgb), ref_rgb, cv::NORM_INF), 0);
  }
}

TEST(ImageFile, PngWrittenHereIsReadByOpenCvAndTheReverse) {
  for (int channels : {1, 3}) {
    SCOPED_TRACE(channels);
    Image im = RandomImage(37, 23, channels, 7 + channels);
    const std::vector<uint8_t> png = EncodePng(im);
    const cv::Mat back = cv::imdecode(png, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.channels(), channels);
    cv::Mat expect = AsMat(im).clone();
    if (channels == 3) cv::cvtColor(expect, expect, cv::COLOR_RGB2BGR);  // imdecode gives BGR
    EXPECT_EQ(cv::norm(back, expect, cv::NORM_INF), 0);
    std::vector<uint8_t> cv_png;
    ASSERT_TRUE(cv::imencode(".png", expect, cv_png));
    Image ours = DecodePng(cv_png, channels);
    EXPECT_EQ(ours.pixels, im.pixels);
  }
}

TEST(ImageFile, BgrRowsWithStrideAreWrittenAsRgb) {
  Image rgb = RandomImage(10, 4, 3, 3);
  cv::Mat bgr;
  cv::cvtColor(AsMat(rgb), bgr, cv::COLOR_RGB2BGR);
  cv::Mat wide(4, 16, CV_8UC3, cv::Scalar(1, 2, 3));
  bgr.copyTo(wide(cv::Rect(0, 0, 10, 4)));
  const cv::Mat roi = wide(cv::Rect(0, 0, 10, 4));
  EXPECT_EQ(DecodePng(EncodePng(roi.data, 10, 4, 3, roi.step, /*bgr=*/true), 3).pixels, rgb.pixels);
}

// Grey from a colour PNG is the BT.601 luminance 0.299 R + 0.587 G + 0.114 B, rounded (in
// cvtColor's 14-bit fixed point, which is within 0.02 DN of the exact value).
TEST(ImageFile, GreyFromColourPngIsTheLuminance) {
  const Image rgb = RandomImage(64, 16, 3, 11);
  const Image grey = DecodePng(EncodePng(rgb), 1);
  ASSERT_EQ(grey.pixels.size(), rgb.pixels.size() / 3);
  for (size_t i = 0; i < grey.pixels.size(); ++i) {
    const uint8_t* p = rgb.pixels.data() + 3 * i;
    const double y = 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
    EXPECT_LE(std::abs(grey.pixels[i] - y), 0.52) << i;
  }
}

TEST(ImageFile, ComposePadsWithWhite) {
  Image a = RandomImage(3, 2, 3, 1), b = RandomImage(2, 4, 3, 2);
  const Image row = Compose({a, b}, true);
  ASSERT_EQ(row.width, 5);
  ASSERT_EQ(row.height, 4);
  EXPECT_EQ(row.Row(3)[0], 255);                  // below a: padding
  EXPECT_EQ(row.Row(1)[0], a.Row(1)[0]);          // a at the left
  EXPECT_EQ(row.Row(3)[3 * 3 + 2], b.Row(3)[2]);  // b at x = 3
  const Image col = Compose({a, b}, false);
  ASSERT_EQ(col.width, 3);
  ASSERT_EQ(col.height, 6);
  EXPECT_EQ(col.Row(2)[2 * 3], 255);  // right of b: padding
  EXPECT_EQ(col.Row(5)[0], b.Row(3)[0]);
}

TEST(ImageFile, BadFilesAreInputErrorsNamingTheFile) {
  const fs::path dir =
      fs::temp_directory_path() / ("vergence_image_file_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ExpectNamed([&] { ReadImage((dir / "missing.png").string(), 1); }, "missing.png", "cannot open");
  testing::Spit(dir / "text.jpg", "not an image at all");
  ExpectNamed([&] { ReadImage((dir / "text.jpg").string(), 1); }, "text.jpg", "not a PNG or JPEG");
  // A real JPEG cut in half, and a PNG cut short: corrupt, not a crash or a partial image.
  const std::string jpeg = testing::Slurp(RecordedImages().front());
  testing::Spit(dir / "cut.jpg", jpeg.substr(0, 600));
  ExpectNamed([&] { ReadImage((dir / "cut.jpg").string(), 1); }, "cut.jpg", "corrupt JPEG");
  std::vector<uint8_t> png = EncodePng(RandomImage(40, 40, 3, 5));
  png.resize(png.size() / 2);
  ExpectNamed([&] { DecodePng(png, 3, "half.png"); }, "half.png", "corrupt");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vergence::imaging
