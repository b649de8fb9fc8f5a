// PNG through libpng, and the fast writer through libdeflate. libpng reports errors by longjmp:
// the functions that call it keep no C++ object with a destructor in their own frame, and write
// only through pointers they are given.
#include <libdeflate.h>
#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>

#include "core/image_codecs.h"
#include "core/image_io.h"
#include "core/vectorise.h"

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
  png_set_compression_level(png, level);
  png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);  // as OpenCV at a level it is given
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

// One row in PNG's byte order (RGB, big-endian samples) behind its Sub filter byte: each byte
// less the one a pixel before it.
FLOORBENCH_KERNEL void SubFilterRow(const std::uint8_t* __restrict raw, int row_bytes,
                                    int pixel_bytes, std::uint8_t* __restrict out) {
  out[0] = 1;  // filter type Sub
  for (int i = 0; i < pixel_bytes; ++i) out[1 + i] = raw[i];
  for (int i = pixel_bytes; i < row_bytes; ++i)
    out[1 + i] = static_cast<std::uint8_t>(raw[i] - raw[i - pixel_bytes]);
}

// Row Y of IMAGE in PNG's order: 16-bit samples big-endian, BGR(A) as RGB(A).
void PngOrderRow(const cv::Mat& image, int y, std::uint8_t* __restrict raw) {
  const std::uint8_t* __restrict p = image.ptr(y);
  const int channels = image.channels(), bytes = image.depth() == CV_16U ? 2 : 1;
  const int samples = image.cols * channels;
  if (channels == 1 && bytes == 1) {
    std::memcpy(raw, p, static_cast<std::size_t>(samples));
  } else if (channels == 1) {
    for (int s = 0; s < samples; ++s) raw[2 * s] = p[2 * s + 1], raw[2 * s + 1] = p[2 * s];
  } else if (channels == 3 && bytes == 1) {
    for (int s = 0; s < samples; s += 3)
      raw[s] = p[s + 2], raw[s + 1] = p[s + 1], raw[s + 2] = p[s];
  } else {
    for (int s = 0; s < samples; s += channels) {
      for (int c = 0; c < channels; ++c) {
        const int from = c == 0 ? 2 : c == 2 ? 0 : c;  // B and R trade places
        for (int b = 0; b < bytes; ++b)
          raw[(s + c) * bytes + b] = p[(s + from) * bytes + bytes - 1 - b];
      }
    }
  }
}

void PutBigEndian(std::uint32_t value, std::uint8_t* out) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(value >> (24 - 8 * i));
}

void AppendChunk(const char* type, const std::uint8_t* data, std::size_t size,
                 std::vector<std::uint8_t>* bytes) {
  std::uint8_t head[8];
  PutBigEndian(static_cast<std::uint32_t>(size), head);
  std::memcpy(head + 4, type, 4);
  bytes->insert(bytes->end(), head, head + 8);
  bytes->insert(bytes->end(), data, data + size);
  std::uint32_t crc = static_cast<std::uint32_t>(libdeflate_crc32(0, head + 4, 4));
  // A null buffer restarts the CRC (as zlib's crc32 does), so an empty chunk skips the call.
  if (size > 0) crc = static_cast<std::uint32_t>(libdeflate_crc32(crc, data, size));
  std::uint8_t tail[4];
  PutBigEndian(crc, tail);
  bytes->insert(bytes->end(), tail, tail + 4);
}

// The fastest writer: rows behind the Sub filter, as OpenCV writes them, compressed by libdeflate
// at its level 1: depth frames in half zlib's level-1 time, noisy colour frames in nine tenths.
bool EncodeFast(const cv::Mat& image, std::vector<std::uint8_t>* bytes, char* message) {
  const int channels = image.channels();
  const int sample_bytes = image.depth() == CV_16U ? 2 : 1;
  const int pixel_bytes = channels * sample_bytes, row_bytes = image.cols * pixel_bytes;
  const std::size_t filtered_size = static_cast<std::size_t>(image.rows) * (row_bytes + 1);
  std::vector<std::uint8_t> filtered(filtered_size), raw(static_cast<std::size_t>(row_bytes));
  for (int y = 0; y < image.rows; ++y) {
    PngOrderRow(image, y, raw.data());
    SubFilterRow(raw.data(), row_bytes, pixel_bytes, &filtered[y * (row_bytes + 1ull)]);
  }
  const std::unique_ptr<libdeflate_compressor, void (*)(libdeflate_compressor*)> compressor(
      libdeflate_alloc_compressor(1), libdeflate_free_compressor);
  if (!compressor) {
    std::snprintf(message, kMessageSize, "out of memory");
    return false;
  }
  std::vector<std::uint8_t> stream(libdeflate_zlib_compress_bound(compressor.get(), filtered_size));
  const std::size_t stream_size = libdeflate_zlib_compress(
      compressor.get(), filtered.data(), filtered_size, stream.data(), stream.size());
  if (stream_size == 0) {
    std::snprintf(message, kMessageSize, "libdeflate could not compress the image");
    return false;
  }
  static constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  bytes->reserve(stream_size + 64);
  bytes->assign(kSignature, kSignature + 8);
  std::uint8_t header[13];
  PutBigEndian(static_cast<std::uint32_t>(image.cols), header);
  PutBigEndian(static_cast<std::uint32_t>(image.rows), header + 4);
  header[8] = static_cast<std::uint8_t>(8 * sample_bytes);
  header[9] = channels == 1 ? 0 : channels == 3 ? 2 : 6;  // grey, RGB, RGBA
  header[10] = header[11] = header[12] = 0;               // deflate, adaptive filters, no interlace
  AppendChunk("IHDR", header, sizeof header, bytes);
  // A chunk holds less than 2^31 bytes; the zlib stream may continue over several.
  constexpr std::size_t kMaxChunk = std::size_t{1} << 30;
  for (std::size_t at = 0; at < stream_size; at += kMaxChunk)
    AppendChunk("IDAT", stream.data() + at, std::min(kMaxChunk, stream_size - at), bytes);
  AppendChunk("IEND", nullptr, 0, bytes);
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
  if (level < 0 ? EncodeFast(image, bytes, message) : EncodeInto(image, level, bytes, message))
    return true;
  *problem = message;
  return false;
}

}  // namespace floorbench::codecs
