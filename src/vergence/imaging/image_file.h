// PNG and JPEG files without OpenCV's codec stack (libpng and libjpeg-turbo): the figures
// vergence writes and the recorded camera images it reads. An Image is 8-bit, row-major,
// channels interleaved: 1 (grey) or 3 (RGB, or BGR where a function says so).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vergence::imaging {

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<uint8_t> pixels;  // width * height * channels
  uint8_t* Row(int y) { return pixels.data() + static_cast<size_t>(y) * width * channels; }
  const uint8_t* Row(int y) const {
    return pixels.data() + static_cast<size_t>(y) * width * channels;
  }
};

// PNG bytes of `height` rows of `width` pixels of `channels` (1 or 3) 8-bit samples, rows
// `stride` bytes apart; `bgr`: three channels are stored blue first (OpenCV's order).
std::vector<uint8_t> EncodePng(const uint8_t* pixels, int width, int height, int channels,
                               size_t stride, bool bgr = false);
std::vector<uint8_t> EncodePng(const Image& image);

// PNG bytes of samples of 8 or 16 bits (`bit_depth`; 16-bit samples in the host's byte order,
// written big-endian as PNG requires) with 1 (grey), 2 (grey + alpha), 3 (RGB) or 4 (RGBA)
// channels, rows `stride` bytes apart: the camera images of a recording, 16 bits kept.
std::vector<uint8_t> EncodePngSamples(const uint8_t* pixels, int width, int height, int channels,
                                      int bit_depth, size_t stride);

// Decodes PNG bytes (any bit depth, palette, grey or colour, with or without alpha: alpha is
// dropped, 16 bits are cut to 8) into `channels` (1: grey, 3: RGB). Throws InputError naming
// `what` for bytes that are not a PNG image.
Image DecodePng(const std::vector<uint8_t>& png, int channels, const std::string& what = "PNG");

// The most pixels a decoded image may have (2^28, e.g. 16384 x 16384): a corrupt header that
// claims more is refused before anything is allocated.
inline constexpr long long kMaxImagePixels = 1LL << 28;

// Decodes PNG or JPEG bytes (told apart by their first bytes) into `channels` (1: grey, 3:
// RGB), as ReadImage does for a file. Throws InputError naming `what` for bytes that are
// neither, corrupt, or larger than kMaxImagePixels.
Image DecodeImage(const std::vector<uint8_t>& bytes, int channels, const std::string& what);

// Reads a PNG or JPEG file (told apart by its first bytes, not its name) into `channels`
// (1: grey, 3: RGB). Grey from colour: JPEG's own luminance (libjpeg's YCbCr conversion, as
// OpenCV's imread does); for PNG, Y = 0.299 R + 0.587 G + 0.114 B (cvtColor's 14-bit fixed
// point), rounded.
// Throws InputError naming the file for a missing, unreadable or corrupt file (a JPEG that
// libjpeg would decode only with a warning, e.g. a truncated one, included).
Image ReadImage(const std::string& path, int channels);

// Panels in a row, each padded with white at the bottom to the tallest (side_by_side), or
// stacked top to bottom, each padded with white on the right to the widest. Same channels.
Image Compose(const std::vector<Image>& panels, bool side_by_side);

}  // namespace vergence::imaging
