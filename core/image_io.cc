#include "core/image_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>

#include "core/types.h"

namespace floorbench {
namespace {

namespace fs = std::filesystem;

enum class Format { kPng, kJpeg, kExr };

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

// PNG: IHDR is the first chunk, width and height big-endian at bytes 16 and 20.
std::optional<cv::Size2l> PngSize(const std::string& head) {
  if (head.size() < 24 || head.compare(12, 4, "IHDR") != 0) return std::nullopt;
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

// OpenEXR: the header's attributes (name, type, size, value) until an empty name; dataWindow is
// a box2i, xMin yMin xMax yMax, little-endian. Every attribute must fit in the file: OpenEXR
// allocates what an attribute claims before reading it (a 1 kB file asking for 1.7 GB).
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

// The checks before any decoder sees the file: its extension's signature and header size.
void CheckHeader(const std::string& path, Format format) {
  static const std::string kPng("\x89PNG\r\n\x1a\n", 8), kJpeg("\xFF\xD8\xFF", 3),
      kExr("\x76\x2f\x31\x01", 4);
  const std::string& signature = format == Format::kPng    ? kPng
                                 : format == Format::kJpeg ? kJpeg
                                                           : kExr;
  const char* name = format == Format::kPng ? "PNG" : format == Format::kJpeg ? "JPEG" : "OpenEXR";
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  const std::uintmax_t file_size = in ? static_cast<std::uintmax_t>(in.tellg()) : 0;
  in.seekg(0);
  std::string head(std::size_t{64} << 10, '\0');  // headers sit in the first 64 kB
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.compare(0, signature.size(), signature) != 0) {
    throw InputError(path + ": not a " + name +
                     " file (its first bytes are not the format's signature)");
  }
  const std::optional<cv::Size2l> size = format == Format::kPng    ? PngSize(head)
                                         : format == Format::kJpeg ? JpegSize(head)
                                                                   : ExrSize(head, file_size, path);
  if (!size) throw InputError(path + ": corrupt " + name + " header (no image size)");
  if (size->width > kMaxImageSide || size->height > kMaxImageSide ||
      size->width * size->height > kMaxImagePixels) {
    throw InputError(path + ": " + std::to_string(size->width) + "x" +
                     std::to_string(size->height) + " pixels is beyond the limit of " +
                     std::to_string(kMaxImageSide) + " a side and " +
                     std::to_string(kMaxImagePixels) + " in all");
  }
}

// libpng and OpenEXR print their own diagnostics on stderr; the InputError says it once, with
// the file's name, so theirs are silenced for the call. stderr is the process's: one reader at a
// time, or a thread restores another's /dev/null for good.
cv::Mat DecodeQuietly(const std::string& path, int flags) {
  static std::once_flag exr_flag;  // OpenCV reads EXR only when asked to; read once, lazily
  std::call_once(exr_flag, [] { ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0); });
  static std::mutex stderr_mutex;
  const std::lock_guard<std::mutex> lock(stderr_mutex);
  std::fflush(stderr);
  const int saved = ::dup(STDERR_FILENO);
  const int null_fd = ::open("/dev/null", O_WRONLY);
  if (saved >= 0 && null_fd >= 0) ::dup2(null_fd, STDERR_FILENO);
  cv::Mat image;
  try {
    image = cv::imread(path, flags);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (saved >= 0) {
    ::dup2(saved, STDERR_FILENO);
    ::close(saved);
  }
  if (null_fd >= 0) ::close(null_fd);
  return image;
}

}  // namespace

cv::Mat ReadImage(const std::string& path, int flags) {
  if (!PathExists(path)) throw InputError(path + ": file not found");
  if (!IsRegularFile(path)) throw InputError(path + ": not a regular file");
  const std::string ext = AsciiLower(fs::path(path).extension().string());
  Format format;
  if (ext == ".png") {
    format = Format::kPng;
  } else if (ext == ".jpg" || ext == ".jpeg") {
    format = Format::kJpeg;
  } else if (ext == ".exr") {
    format = Format::kExr;
  } else {
    throw InputError(path + ": unsupported image format (use .png, .jpg or .exr)");
  }
  CheckHeader(path, format);
  cv::Mat image = DecodeQuietly(path, flags);
  if (image.empty()) {
    throw InputError(path + ": cannot be decoded as an image (corrupt or truncated)");
  }
  return image;
}

cv::Mat3b ReadColourImage(const std::string& path) { return ReadImage(path, cv::IMREAD_COLOR); }

}  // namespace floorbench
