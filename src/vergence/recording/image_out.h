// Camera images of a recording as files: a raw sensor_msgs Image as PNG (every encoding
// import knows, 16 bits kept 16 bits, big-endian data and row padding honoured, Bayer
// mosaics debayered by OpenCV's cvtColor), a CompressedImage's bytes as they are, named by
// what they contain.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "vergence/recording/messages.h"

namespace vergence::recording {

// The raw encodings RawImageToPng accepts (sensor_msgs/image_encodings names).
std::vector<std::string> RawImageEncodings();

// PNG bytes of a raw image: mono8/mono16 (and 8UC1/16UC1) as grey, rgb8/bgr8/rgb16/bgr16 as
// RGB, rgba8/bgra8/rgba16/bgra16 as RGBA, bayer_{rggb,bggr,gbrg,grbg}{8,16} debayered to
// RGB (cv::cvtColor, the pattern's COLOR_Bayer*2RGB code). Throws InputError naming `where`
// for an unknown encoding (with the known ones and the nearest suggested), a step shorter
// than a row, or data shorter than step * height.
std::vector<std::uint8_t> RawImageToPng(const Image& image, const std::string& where);

// The file extension of a compressed image ("png", "jpg") from its first bytes (the format
// field, "jpeg" or "rgb8; jpeg compressed bgr8", is a writer's claim; the bytes are what a
// reader will see). Throws InputError naming `where` for bytes that are neither.
std::string CompressedImageExtension(const CompressedImage& image, const std::string& where);

}  // namespace vergence::recording
