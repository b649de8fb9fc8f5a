// The one reader and writer of image files (depth, labels, colour frames, distortion patterns,
// checkerboard pictures, overlays): PNG, JPEG and OpenEXR by their extension, through their
// reference libraries (image_codecs.h), after the checks that keep hostile files from reaching a
// decoder that allocates without bound.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace floorbench {

// Bounds on a header's size, checked before decoding: a few bytes of PNG may ask for gigabytes.
inline constexpr int kMaxImageSide = 16384;
inline constexpr long long kMaxImagePixels = 1LL << 24;  // 4096 x 4096, a 12 MP photo

enum class ImageFormat { kPng, kJpeg, kExr };
// The format PATH's extension names (.png; .jpg or .jpeg; .exr; in any case), or none.
std::optional<ImageFormat> ImageFormatOf(const std::string& path);

// The format whose signature BYTES start with, or none.
std::optional<ImageFormat> ImageFormatOfBytes(const std::uint8_t* bytes, std::size_t size);
// ReadImage's checks before decoding, on an image held in memory (a glTF texture): FORMAT's
// signature, a header within the limits, chunks and attributes that fit in SIZE bytes. Throws
// InputError "WHAT: the problem".
void CheckImageBytes(const std::uint8_t* bytes, std::size_t size, ImageFormat format,
                     const std::string& what);

// Reads PATH as it is stored: 8- or 16-bit grey, BGR or BGRA for PNG and JPEG (16-bit samples in
// host order, palettes expanded, a grey PNG with alpha as BGRA), 32-bit float for EXR (one
// channel: Y or the file's only one; or B, G, R and A). Throws InputError naming the file and
// the problem: missing, not a regular file, another extension, first bytes not the extension's
// signature, a header that cannot be read, asks for more than kMaxImageSide a side or
// kMaxImagePixels, or has an attribute larger than the file, or bytes that do not decode.
cv::Mat ReadImage(const std::string& path);

// 8-bit BGR: grey expanded, alpha dropped, 16-bit samples cut to their high byte, EXR's floats
// scaled by 255 (what colour frames and overlays need).
cv::Mat3b ReadColourImage(const std::string& path);

// Why IMAGE cannot be written to PATH, or none: PNG holds 8- or 16-bit images of 1, 3 or 4
// channels, JPEG 8-bit of 1 or 3, EXR 32-bit float of 1, 3 or 4; other extensions none.
std::optional<std::string> ImageWriteProblem(const cv::Mat& image, const std::string& path);

// Encodes IMAGE in the format of PATH's extension (JPEG at quality 95) and writes it to PATH, not
// atomically: outputs go through depth_io.h's WriteImageAtomic. False when the file cannot be
// written; std::invalid_argument when ImageWriteProblem has a reason (a programmer's error).
bool WriteImageFile(const cv::Mat& image, const std::string& path);

// IMAGE as PNG bytes at zlib LEVEL (0-9, libpng's adaptive filters; negative, the default: the
// fastest, the Sub filter and libdeflate's level 1, what frames are written with).
// std::invalid_argument for a type PNG cannot hold.
std::vector<std::uint8_t> EncodePng(const cv::Mat& image, int level = -1);

}  // namespace floorbench
