// PNG through libpng. libpng reports errors by longjmp: the functions that call it keep no C++
// object with a destructor in their own frame, and write only through pointers they are given.
#include <png.h>
#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <new>

#include "core/image_codecs.h"
#include "core/image_io.h"

namespace floorbench::codecs {
namespace {

constexpr std::size_t kMessageSize = 256;

void OnError(png_structp png, png_const_charp message) {
  std::snprintf(static_cast<char*>(png_get_error_ptr(png)), kMessageSize, "%s", message);
  png_longjmp(png, 1);
}
void OnWarning(png_structp, png_const_charp) {}  // the image is still good; stderr stays quiet

bool DecodeInto(std::FILE* file, bool colour, cv::Mat* image, char* message) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, message, OnError, OnWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    std::snprintf(message, kMessageSize, "out of memory");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, file);
  png_set_user_limits(png, kMaxImageSide, kMaxImageSide);
  png_read_info(png, info);
  const int type = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  const bool rgb = (type & PNG_COLOR_MASK_COLOR) != 0;
  // OpenCV's channels: alpha from an alpha channel, or a colour image's tRNS chunk.
  const bool alpha = !colour && ((type & PNG_COLOR_MASK_ALPHA) != 0 ||
                                 (rgb && png_get_valid(png, info, PNG_INFO_tRNS) != 0));
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (!rgb && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (alpha) {
    png_set_tRNS_to_alpha(png);
    if (!rgb) png_set_gray_to_rgb(png);
  } else {
    png_set_strip_alpha(png);
  }
  if (colour && !rgb) png_set_gray_to_rgb(png);
  if (depth == 16 && colour) png_set_strip_16(png);
  if (depth == 16 && !colour) png_set_swap(png);  // PNG is big-endian, the host little
  png_set_bgr(png);
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  const int cv_depth = png_get_bit_depth(png, info) == 16 ? CV_16U : CV_8U;
  image->create(static_cast<int>(png_get_image_height(png, info)),
                static_cast<int>(png_get_image_width(png, info)), CV_MAKETYPE(cv_depth, channels));
  for (int pass = 0; pass < passes; ++pass) {
    for (int y = 0; y < image->rows; ++y) png_read_row(png, image->ptr(y), nullptr);
  }
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

void Append(png_structp png, png_bytep data, png_size_t size) {
  auto* bytes = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  try {
    bytes->insert(bytes->end(), data, data + size);
  } catch (const std::bad_alloc&) {
    png_error(png, "out of memory");
  }
}
void Flush(png_structp) {}

bool EncodeInto(const cv::Mat& image, int level, std::vector<std::uint8_t>* bytes, char* message) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, message, OnError, OnWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(message, kMessageSize, "out of memory");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, bytes, Append, Flush);
  if (level >= 0) {
    png_set_compression_level(png, level);
  } else {
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(png, Z_BEST_SPEED);
  }
  png_set_compression_strategy(png, level >= 0 ? Z_DEFAULT_STRATEGY : Z_RLE);  // as OpenCV
  const int channels = image.channels();
  const int type = channels == 1   ? PNG_COLOR_TYPE_GRAY
                   : channels == 3 ? PNG_COLOR_TYPE_RGB
                                   : PNG_COLOR_TYPE_RGB_ALPHA;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols),
               static_cast<png_uint_32>(image.rows), image.depth() == CV_16U ? 16 : 8, type,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (image.depth() == CV_16U) png_set_swap(png);
  if (channels > 1) png_set_bgr(png);
  for (int y = 0; y < image.rows; ++y) png_write_row(png, image.ptr(y));
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

cv::Mat DecodePng(const std::string& path, bool colour, std::string* problem) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) {
    *problem = std::strerror(errno);
    return {};
  }
  cv::Mat image;
  char message[kMessageSize] = "";
  const bool ok = DecodeInto(file, colour, &image, message);
  std::fclose(file);
  if (ok) return image;
  *problem = message;
  return {};
}

bool EncodePng(const cv::Mat& image, int level, std::vector<std::uint8_t>* bytes,
               std::string* problem) {
  bytes->clear();
  char message[kMessageSize] = "";
  if (EncodeInto(image, level, bytes, message)) return true;
  *problem = message;
  return false;
}

}  // namespace floorbench::codecs
