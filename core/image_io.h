// The one reader of image files (depth, labels, colour frames, distortion patterns, checkerboard
// pictures): what cv::imread decodes, after the checks that keep hostile files from reaching a
// decoder that aborts or allocates without bound.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

namespace floorbench {

// Bounds on a header's size, checked before decoding: a few bytes of PNG may ask for gigabytes.
inline constexpr int kMaxImageSide = 16384;
inline constexpr long long kMaxImagePixels = 1LL << 24;  // 4096 x 4096, a 12 MP photo

// Reads PATH (.png, .jpg/.jpeg or .exr) as cv::imread(path, flags). Throws InputError naming the
// file and the problem: missing, not a regular file, another extension, first bytes not the
// extension's signature (OpenCV picks its decoder by content: a corrupt .png that looks like
// DICOM reaches GDCM, which aborts the process), a header that cannot be read or asks for more
// than kMaxImageSide a side or kMaxImagePixels, or bytes that do not decode.
cv::Mat ReadImage(const std::string& path, int flags = cv::IMREAD_UNCHANGED);

// 8-bit BGR, grey images expanded (what colour frames and overlays need).
cv::Mat3b ReadColourImage(const std::string& path);

}  // namespace floorbench
