// Fuzz target: the PNG and JPEG decoders of the camera images of a recording or a calibration
// folder (imaging::DecodeImage, what ReadImage does with a file's bytes), to grey and to RGB.
// An accepted image has the size it claims (at least one pixel, at most kMaxImagePixels), the
// same width and height in both, and decodes the same twice; a decoded PNG encoded again
// (EncodePng) decodes to exactly the same pixels.
#include <png.h>

#include "fuzz_common.h"
#include "vergence/imaging/image_file.h"

namespace {

using vergence::imaging::Image;

void CheckImage(const Image& im, int channels) {
  FUZZ_CHECK(im.channels == channels, "channels " + std::to_string(im.channels));
  FUZZ_CHECK(im.width > 0 && im.height > 0, "an empty image accepted");
  FUZZ_CHECK(static_cast<long long>(im.width) * im.height <= vergence::imaging::kMaxImagePixels,
             "more pixels than the limit");
  FUZZ_CHECK(im.pixels.size() == static_cast<size_t>(im.width) * im.height * channels,
             "the pixel buffer is not width x height x channels");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  const bool png = size >= 8 && png_sig_cmp(data, 0, 8) == 0;
  vergence::fuzz::RunParser([&] {
    const Image rgb = vergence::imaging::DecodeImage(bytes, 3, "image");
    CheckImage(rgb, 3);
    const Image grey = vergence::imaging::DecodeImage(bytes, 1, "image");
    CheckImage(grey, 1);
    FUZZ_CHECK(grey.width == rgb.width && grey.height == rgb.height,
               "grey and RGB decodes of different sizes");
    FUZZ_CHECK(vergence::imaging::DecodeImage(bytes, 3, "image").pixels == rgb.pixels,
               "two decodes of the same bytes differ");
    if (png) {
      for (const Image* im : {&rgb, &grey}) {
        const Image again =
            vergence::imaging::DecodeImage(vergence::imaging::EncodePng(*im), im->channels, "re");
        FUZZ_CHECK(
            again.width == im->width && again.height == im->height && again.pixels == im->pixels,
            "a decoded PNG, encoded again, decodes to other pixels");
      }
    }
  });
  return 0;
}
