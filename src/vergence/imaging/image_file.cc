#include "vergence/imaging/image_file.h"

#include <jpeglib.h>
#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>

#include "vergence/util/error.h"

namespace vergence::imaging {
namespace {

// libpng reports errors through a longjmp to the png_struct's jump buffer; the code between
// setjmp and the calls that may fail holds no object with a destructor.
void AppendBytes(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}

struct PngReadSource {
  const uint8_t* data;
  size_t size, pos;
};

void ReadBytes(png_structp png, png_bytep data, png_size_t n) {
  auto* src = static_cast<PngReadSource*>(png_get_io_ptr(png));
  if (src->size - src->pos < n) png_error(png, "truncated PNG data");
  std::memcpy(data, src->data + src->pos, n);
  src->pos += n;
}

void Quiet(png_structp, png_const_charp) {}

// RGB to grey as OpenCV's cvtColor: Y = (4899 R + 9617 G + 1868 B + 2^13) >> 14.
Image ToGrey(const Image& rgb) {
  Image g;
  g.width = rgb.width;
  g.height = rgb.height;
  g.channels = 1;
  g.pixels.resize(static_cast<size_t>(g.width) * g.height);
  for (size_t i = 0; i < g.pixels.size(); ++i) {
    const uint8_t* p = rgb.pixels.data() + 3 * i;
    g.pixels[i] = static_cast<uint8_t>((4899 * p[0] + 9617 * p[1] + 1868 * p[2] + 8192) >> 14);
  }
  return g;
}

bool DecodePngInto(const uint8_t* data, size_t size, Image* out, std::string* why) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, Quiet);
  if (png == nullptr) {
    *why = "out of memory";
    return false;
  }
  png_infop info = png_create_info_struct(png);
  PngReadSource src{data, size, 0};
  // Set after setjmp and read after a longjmp: volatile, or its value there is indeterminate
  // (the row table leaked on every corrupt PNG; found by LeakSanitizer).
  std::vector<png_bytep>* volatile rows = nullptr;
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    delete rows;
    png_destroy_read_struct(&png, &info, nullptr);
    *why = "corrupt or unsupported PNG data";
    return false;
  }
  png_set_read_fn(png, &src, ReadBytes);
  png_read_info(png, info);
  png_set_expand(png);  // palette -> RGB, grey < 8 bits -> 8, tRNS -> alpha
  png_set_strip_16(png);
  png_set_strip_alpha(png);
  png_set_gray_to_rgb(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  if (png_get_channels(png, info) != 3 || w == 0 || h == 0) png_error(png, "unsupported layout");
  if (static_cast<long long>(w) * h > kMaxImagePixels) png_error(png, "more than 2^28 pixels");
  out->width = static_cast<int>(w);
  out->height = static_cast<int>(h);
  out->channels = 3;
  out->pixels.assign(static_cast<size_t>(w) * h * 3, 0);
  rows = new std::vector<png_bytep>(h);
  for (png_uint_32 y = 0; y < h; ++y) (*rows)[y] = out->Row(static_cast<int>(y));
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  delete rows;
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

// libjpeg's error exit jumps back here instead of calling exit().
struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void JpegFail(j_common_ptr cinfo) {
  auto* e = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, e->message);
  std::longjmp(e->jump, 1);
}

// A warning (msg_level -1) means corrupt data that libjpeg would decode anyway (a truncated
// file comes back padded with grey): refused, as a silently wrong image would be.
void JpegMessage(j_common_ptr cinfo, int msg_level) {
  if (msg_level < 0) JpegFail(cinfo);
}

bool DecodeJpegInto(const uint8_t* data, size_t size, int channels, Image* out, std::string* why) {
  jpeg_decompress_struct cinfo;
  JpegError err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = JpegFail;
  err.mgr.emit_message = JpegMessage;
  err.message[0] = '\0';
  if (setjmp(err.jump)) {
    jpeg_destroy_decompress(&cinfo);
    *why = std::string("corrupt JPEG data (") + err.message + ")";
    return false;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, data, static_cast<unsigned long>(size));
  jpeg_read_header(&cinfo, TRUE);
  cinfo.out_color_space = channels == 1 ? JCS_GRAYSCALE : JCS_RGB;
  jpeg_start_decompress(&cinfo);
  if (cinfo.output_components != channels || cinfo.output_width == 0) {
    std::snprintf(err.message, sizeof(err.message), "%d components", cinfo.output_components);
    std::longjmp(err.jump, 1);  // with this message, not libjpeg's last one
  }
  if (static_cast<long long>(cinfo.output_width) * cinfo.output_height > kMaxImagePixels) {
    std::snprintf(err.message, sizeof(err.message), "%ux%u: more than 2^28 pixels",
                  cinfo.output_width, cinfo.output_height);
    std::longjmp(err.jump, 1);
  }
  out->width = static_cast<int>(cinfo.output_width);
  out->height = static_cast<int>(cinfo.output_height);
  out->channels = channels;
  out->pixels.assign(static_cast<size_t>(out->width) * out->height * channels, 0);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = out->Row(static_cast<int>(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return true;
}

void CheckChannels(int channels) {
  if (channels != 1 && channels != 3) {
    throw std::invalid_argument("images have 1 or 3 channels, not " + std::to_string(channels));
  }
}

}  // namespace

namespace {

// How a PNG is written: the figures' settings (EncodePng) or the imported images'
// (EncodePngSamples).
struct PngLayout {
  int colour_type = PNG_COLOR_TYPE_GRAY;
  int bit_depth = 8;
  bool bgr = false;        // 3 channels stored B, G, R
  bool filter_up = false;  // the "up" filter on every row instead of libpng's adaptive choice
};

// The one libpng writer: rows `stride` bytes apart, zlib level 3; 16-bit samples in the host's
// order (swapped to PNG's big-endian on a little-endian host).
std::vector<uint8_t> WritePng(const uint8_t* pixels, int width, int height, size_t stride,
                              const PngLayout& layout) {
  std::vector<uint8_t> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, Quiet);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("PNG encoding failed");
  }
  png_set_write_fn(png, &out, AppendBytes, nullptr);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
               layout.bit_depth, layout.colour_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // zlib level 3 instead of 6: on the figures vergence draws (flat colours, axes, text), with
  // the "up" filter on every row instead of libpng's adaptive choice per row, a third less time
  // to encode for 4-9 % larger files (measured: a 751 x 720 map 154 -> 161 kB, the paper
  // batch's six plots 148 -> 162 kB; `stability-map --png` 56 -> 39 ms, the batch's report
  // 86 -> 53 ms; reports/benchmarks.md).
  png_set_compression_level(png, 3);
  if (layout.filter_up) png_set_filter(png, 0, PNG_FILTER_UP);
  png_write_info(png, info);
  if (layout.bgr) png_set_bgr(png);
  const uint16_t one = 1;
  if (layout.bit_depth == 16 && *reinterpret_cast<const uint8_t*>(&one) == 1) png_set_swap(png);
  for (int y = 0; y < height; ++y) {
    png_write_row(png, const_cast<png_bytep>(pixels + static_cast<size_t>(y) * stride));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

}  // namespace

std::vector<uint8_t> EncodePng(const uint8_t* pixels, int width, int height, int channels,
                               size_t stride, bool bgr) {
  CheckChannels(channels);
  if (width <= 0 || height <= 0) throw std::invalid_argument("EncodePng: empty image");
  PngLayout layout;
  layout.colour_type = channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB;
  layout.bgr = bgr && channels == 3;
  layout.filter_up = true;
  return WritePng(pixels, width, height, stride, layout);
}

std::vector<uint8_t> EncodePng(const Image& image) {
  return EncodePng(image.pixels.data(), image.width, image.height, image.channels,
                   static_cast<size_t>(image.width) * image.channels);
}

std::vector<uint8_t> EncodePngSamples(const uint8_t* pixels, int width, int height, int channels,
                                      int bit_depth, size_t stride) {
  if (channels < 1 || channels > 4) throw std::invalid_argument("EncodePngSamples: channels");
  if (bit_depth != 8 && bit_depth != 16) throw std::invalid_argument("EncodePngSamples: depth");
  if (width <= 0 || height <= 0) throw std::invalid_argument("EncodePngSamples: empty image");
  static constexpr int kColour[5] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                     PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
  PngLayout layout;
  layout.colour_type = kColour[channels];
  layout.bit_depth = bit_depth;
  return WritePng(pixels, width, height, stride, layout);
}

Image DecodePng(const std::vector<uint8_t>& png, int channels, const std::string& what) {
  CheckChannels(channels);
  Image rgb;
  std::string why;
  Require(png.size() >= 8 && png_sig_cmp(png.data(), 0, 8) == 0, "not a PNG image", what);
  Require(DecodePngInto(png.data(), png.size(), &rgb, &why), why, what);
  return channels == 1 ? ToGrey(rgb) : rgb;
}

Image DecodeImage(const std::vector<uint8_t>& bytes, int channels, const std::string& what) {
  CheckChannels(channels);
  Image image;
  std::string why;
  if (bytes.size() >= 8 && png_sig_cmp(bytes.data(), 0, 8) == 0) {
    Require(DecodePngInto(bytes.data(), bytes.size(), &image, &why), why, what);
    return channels == 1 ? ToGrey(image) : image;
  }
  Require(bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF,
          "not a PNG or JPEG image (expected the file to start with a PNG or JPEG signature)",
          what);
  Require(DecodeJpegInto(bytes.data(), bytes.size(), channels, &image, &why), why, what);
  return image;
}

Image ReadImage(const std::string& path, int channels) {
  CheckChannels(channels);
  std::ifstream in(path, std::ios::binary);
  Require(static_cast<bool>(in), "cannot open the image", path);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  Require(!in.bad(), "cannot read the image", path);
  return DecodeImage(bytes, channels, path);
}

Image Compose(const std::vector<Image>& panels, bool side_by_side) {
  Image out;
  if (panels.empty()) return out;
  out.channels = panels.front().channels;
  for (const Image& p : panels) {
    if (p.channels != out.channels) throw std::invalid_argument("Compose: mixed channels");
    if (side_by_side) {
      out.width += p.width;
      out.height = std::max(out.height, p.height);
    } else {
      out.height += p.height;
      out.width = std::max(out.width, p.width);
    }
  }
  out.pixels.assign(static_cast<size_t>(out.width) * out.height * out.channels, 255);
  int at = 0;
  for (const Image& p : panels) {
    const size_t row_bytes = static_cast<size_t>(p.width) * p.channels;
    for (int y = 0; y < p.height; ++y) {
      uint8_t* dst =
          side_by_side ? out.Row(y) + static_cast<size_t>(at) * out.channels : out.Row(at + y);
      std::memcpy(dst, p.Row(y), row_bytes);
    }
    at += side_by_side ? p.width : p.height;
  }
  return out;
}

}  // namespace vergence::imaging
