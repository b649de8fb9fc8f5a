#include "core/image_io.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>
#include <utility>

#include "core/image_codecs.h"
#include "core/types.h"

namespace floorbench {
namespace {

namespace fs = std::filesystem;

std::uint32_t Big32(const std::string& b, std::size_t at) {
  return (std::uint32_t(std::uint8_t(b[at])) << 24) |
         (std::uint32_t(std::uint8_t(b[at + 1])) << 16) |
         (std::uint32_t(std::uint8_t(b[at + 2])) << 8) | std::uint8_t(b[at + 3]);
}
std::uint32_t Big16(const std::string& b, std::size_t at) {
  return (std::uint32_t(std::uint8_t(b[at])) << 8) | std::uint8_t(b[at + 1]);
}
std::int32_t Little32(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | std::uint8_t(b[at + i]);
  return static_cast<std::int32_t>(v);
}

// PNG: IHDR is the first chunk, width and height big-endian at bytes 16 and 20. Every chunk
// (length, type, data, CRC) must fit in the file: stb_image reserves what an IDAT chunk claims.
std::optional<cv::Size2l> PngSize(const std::string& head, std::uintmax_t total_size,
                                  const std::string& what) {
  if (head.size() < 24 || head.compare(12, 4, "IHDR") != 0) return std::nullopt;
  for (std::uintmax_t at = 8; at + 8 <= head.size();) {
    const std::uint32_t length = Big32(head, at);
    const std::string type = head.substr(at + 4, 4);
    if (at + 12 + length > total_size) {
      throw InputError(what + ": corrupt PNG (chunk '" + type + "' claims " +
                       std::to_string(length) + " bytes, past the end of the " +
                       std::to_string(total_size) + "-byte file)");
    }
    if (type == "IEND") break;
    at += 12 + length;
  }
  return cv::Size2l(Big32(head, 16), Big32(head, 20));
}

// JPEG: the first start-of-frame marker's height and width, after skipping other segments.
std::optional<cv::Size2l> JpegSize(const std::string& head) {
  std::size_t at = 2;
  while (at + 9 <= head.size() && std::uint8_t(head[at]) == 0xFF) {
    const std::uint8_t marker = std::uint8_t(head[at + 1]);
    const bool sof =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) return cv::Size2l(Big16(head, at + 7), Big16(head, at + 5));
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0xDA || marker == 0xD9) return std::nullopt;  // scan before any frame header
    at += 2 + Big16(head, at + 2);
  }
  return std::nullopt;
}

// An EXR channel list: name, pixel type (0-2), 4 bytes, x and y sampling; an empty name ends it.
// Only full-resolution channels: a sampling of 0 or -1 made OpenEXR size a line buffer at 1.6 GB.
void CheckExrChannels(const std::string& head, std::size_t at, std::size_t end,
                      const std::string& path) {
  while (at < end && head[at] != '\0') {
    const std::size_t name_end = head.find('\0', at);
    if (name_end == std::string::npos || name_end + 17 > end) break;
    const std::string name = head.substr(at, std::min<std::size_t>(name_end - at, 64));
    const std::int32_t type = Little32(head, name_end + 1);
    const std::int32_t x = Little32(head, name_end + 9), y = Little32(head, name_end + 13);
    if (type < 0 || type > 2 || x != 1 || y != 1) {
      throw InputError(path + ": unsupported OpenEXR channel '" + name + "' (pixel type " +
                       std::to_string(type) + ", sampling " + std::to_string(x) + "x" +
                       std::to_string(y) + "; floorbench reads full-resolution channels)");
    }
    at = name_end + 17;
  }
}

// OpenEXR: the header's attributes (name, type, size, value) until an empty name; dataWindow is
// a box2i, xMin yMin xMax yMax, little-endian. Every attribute must fit in the file: OpenEXR
// allocates what an attribute claims before reading it (a 1 kB file asking for 1.7 GB). The
// attributes OpenEXR itself reads must have their types, or it falls back on defaults.
std::optional<cv::Size2l> ExrSize(const std::string& head, std::uintmax_t file_size,
                                  const std::string& path) {
  std::optional<cv::Size2l> size;
  std::size_t at = 8;
  while (at < head.size() && head[at] != '\0') {
    const std::size_t name_end = head.find('\0', at);
    if (name_end == std::string::npos) return size;
    const std::size_t type_end = head.find('\0', name_end + 1);
    if (type_end == std::string::npos || type_end + 5 > head.size()) return size;
    const std::int32_t claimed = Little32(head, type_end + 1);
    const std::size_t value = type_end + 5;
    const std::string name = head.substr(at, std::min<std::size_t>(name_end - at, 64));
    if (claimed < 0 || value + static_cast<std::uintmax_t>(claimed) > file_size) {
      throw InputError(path + ": corrupt OpenEXR header (attribute '" + name + "' claims " +
                       std::to_string(claimed) + " bytes, past the end of the " +
                       std::to_string(file_size) + "-byte file)");
    }
    if (value + static_cast<std::size_t>(claimed) > head.size()) return size;
    static const std::pair<const char*, const char*> kTypes[] = {
        {"channels", "chlist"},     {"compression", "compression"}, {"dataWindow", "box2i"},
        {"displayWindow", "box2i"}, {"lineOrder", "lineOrder"},     {"tiles", "tiledesc"}};
    const std::string type = head.substr(name_end + 1, type_end - name_end - 1);
    for (const auto& [known, required] : kTypes) {
      if (name == known && type != required) {
        throw InputError(path + ": corrupt OpenEXR header (attribute '" + name + "' is of type '" +
                         type.substr(0, 32) + "', not " + required + ")");
      }
    }
    if (name == "channels") CheckExrChannels(head, value, value + claimed, path);
    if (name == "dataWindow" && claimed == 16) {
      const long long w = 1LL + Little32(head, value + 8) - Little32(head, value);
      const long long h = 1LL + Little32(head, value + 12) - Little32(head, value + 4);
      if (w <= 0 || h <= 0) return std::nullopt;
      size = cv::Size2l(w, h);
    }
    at = value + static_cast<std::size_t>(claimed);
  }
  return size;
}

const std::string& Signature(ImageFormat format) {
  static const std::string kPng("\x89PNG\r\n\x1a\n", 8), kJpeg("\xFF\xD8\xFF", 3),
      kExr("\x76\x2f\x31\x01", 4);
  return format == ImageFormat::kPng ? kPng : format == ImageFormat::kJpeg ? kJpeg : kExr;
}

// The checks before any decoder sees an image: its format's signature and header. HEAD is the
// image's first bytes (all of them, or 64 kB of a file), TOTAL its size, WHAT its name.
void CheckHead(const std::string& head, std::uintmax_t total, ImageFormat format,
               const std::string& what) {
  const char* name = format == ImageFormat::kPng    ? "PNG"
                     : format == ImageFormat::kJpeg ? "JPEG"
                                                    : "OpenEXR";
  if (head.compare(0, Signature(format).size(), Signature(format)) != 0) {
    throw InputError(what + ": not a " + name +
                     " file (its first bytes are not the format's signature)");
  }
  const std::optional<cv::Size2l> size = format == ImageFormat::kPng ? PngSize(head, total, what)
                                         : format == ImageFormat::kJpeg
                                             ? JpegSize(head)
                                             : ExrSize(head, total, what);
  if (!size) throw InputError(what + ": corrupt " + name + " header (no image size)");
  if (size->width > kMaxImageSide || size->height > kMaxImageSide ||
      size->width * size->height > kMaxImagePixels) {
    throw InputError(what + ": " + std::to_string(size->width) + "x" +
                     std::to_string(size->height) + " pixels is beyond the limit of " +
                     std::to_string(kMaxImageSide) + " a side and " +
                     std::to_string(kMaxImagePixels) + " in all");
  }
}

void CheckHeader(const std::string& path, ImageFormat format) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  const std::uintmax_t file_size = in ? static_cast<std::uintmax_t>(in.tellg()) : 0;
  in.seekg(0);
  std::string head(std::size_t{64} << 10, '\0');  // headers sit in the first 64 kB
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  CheckHead(head, file_size, format, path);
}

}  // namespace

std::optional<ImageFormat> ImageFormatOfBytes(const std::uint8_t* bytes, std::size_t size) {
  for (const ImageFormat format : {ImageFormat::kPng, ImageFormat::kJpeg, ImageFormat::kExr}) {
    const std::string& signature = Signature(format);
    if (size >= signature.size() &&
        std::equal(signature.begin(), signature.end(), bytes,
                   [](char a, std::uint8_t b) { return static_cast<std::uint8_t>(a) == b; })) {
      return format;
    }
  }
  return std::nullopt;
}

void CheckImageBytes(const std::uint8_t* bytes, std::size_t size, ImageFormat format,
                     const std::string& what) {
  const std::string head(reinterpret_cast<const char*>(bytes),
                         std::min<std::size_t>(size, std::size_t{64} << 10));
  CheckHead(head, size, format, what);
}

std::optional<ImageFormat> ImageFormatOf(const std::string& path) {
  const std::string ext = AsciiLower(fs::path(path).extension().string());
  if (ext == ".png") return ImageFormat::kPng;
  if (ext == ".jpg" || ext == ".jpeg") return ImageFormat::kJpeg;
  if (ext == ".exr") return ImageFormat::kExr;
  return std::nullopt;
}

namespace {

cv::Mat Decode(const std::string& path, bool colour) {
  if (!PathExists(path)) throw InputError(path + ": file not found");
  if (!IsRegularFile(path)) throw InputError(path + ": not a regular file");
  const std::optional<ImageFormat> format = ImageFormatOf(path);
  if (!format) throw InputError(path + ": unsupported image format (use .png, .jpg or .exr)");
  CheckHeader(path, *format);
  std::string problem;
  cv::Mat image = *format == ImageFormat::kPng    ? codecs::DecodePng(path, colour, &problem)
                  : *format == ImageFormat::kJpeg ? codecs::DecodeJpeg(path, colour, &problem)
                                                  : codecs::DecodeExr(path, &problem);
  if (image.empty()) {
    throw InputError(path + ": cannot be decoded as an image (corrupt or truncated" +
                     (problem.empty() ? std::string() : ": " + problem) + ")");
  }
  return image;
}

}  // namespace

cv::Mat ReadImage(const std::string& path) { return Decode(path, false); }

cv::Mat3b ReadColourImage(const std::string& path) {
  cv::Mat image = Decode(path, true);
  if (image.depth() == CV_32F) image.convertTo(image, CV_8U, 255.0);
  if (image.channels() == 1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2BGR);
  return image;
}

namespace {

std::optional<std::string> FormatProblem(const cv::Mat& image, ImageFormat format) {
  const int depth = image.depth(), channels = image.channels();
  if (image.empty()) return "an empty image";
  switch (format) {
    case ImageFormat::kPng:
      if ((depth == CV_8U || depth == CV_16U) && channels != 2 && channels <= 4) return {};
      return "PNG holds 8- or 16-bit images of 1, 3 or 4 channels";
    case ImageFormat::kJpeg:
      if (depth == CV_8U && (channels == 1 || channels == 3)) return {};
      return "JPEG holds 8-bit images of 1 or 3 channels";
    case ImageFormat::kExr:
      if (depth == CV_32F && channels != 2 && channels <= 4) return {};
      return "EXR holds 32-bit float images of 1, 3 or 4 channels";
  }
  return {};
}

}  // namespace

std::optional<std::string> ImageWriteProblem(const cv::Mat& image, const std::string& path) {
  const std::optional<ImageFormat> format = ImageFormatOf(path);
  if (!format) return "not a .png, .jpg or .exr file name";
  return FormatProblem(image, *format);
}

bool WriteImageFile(const cv::Mat& image, const std::string& path) {
  if (const auto problem = ImageWriteProblem(image, path)) {
    throw std::invalid_argument(path + ": " + *problem);
  }
  const ImageFormat format = *ImageFormatOf(path);
  std::string problem;
  if (format == ImageFormat::kExr) return codecs::WriteExr(image, path, &problem);
  std::vector<std::uint8_t> bytes;
  const bool encoded = format == ImageFormat::kPng
                           ? codecs::EncodePng(image, -1, &bytes, &problem)
                           : codecs::EncodeJpeg(image, 95, &bytes, &problem);
  if (!encoded) return false;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  out.close();
  return static_cast<bool>(out);
}

std::vector<std::uint8_t> EncodePng(const cv::Mat& image, int level) {
  if (const auto problem = FormatProblem(image, ImageFormat::kPng)) {
    throw std::invalid_argument(*problem);
  }
  std::vector<std::uint8_t> bytes;
  std::string problem;
  if (!codecs::EncodePng(image, level, &bytes, &problem)) {
    throw std::runtime_error("cannot encode a PNG: " + problem);
  }
  return bytes;
}

}  // namespace floorbench
