// The image codecs behind image_io.h, each on its reference library: libpng, libjpeg-turbo,
// OpenEXR. Pixels are laid out as OpenCV lays them out (BGR order, 16-bit samples in host order),
// so cv::imread's files and ours are the same images. Core's own: OpenCV's imgcodecs is not
// linked, as it pulls GDAL, GDCM and 100 more libraries into every process and dispatches a file
// by its content to any of them.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace floorbench::codecs {

// Decoders: the image, or an empty Mat and the library's reason in *problem. `colour` gives 8-bit
// BGR (grey expanded, alpha dropped, 16 bits cut to 8); otherwise the file's own channels and
// depth (grey, BGR, BGRA; grey with alpha as BGRA; palettes expanded).
cv::Mat DecodePng(const std::string& path, bool colour, std::string* problem);
cv::Mat DecodeJpeg(const std::string& path, bool colour, std::string* problem);
// 32-bit float: one channel (Y, or the file's only channel) or B, G, R (and A), half and uint
// channels converted.
cv::Mat DecodeExr(const std::string& path, std::string* problem);

// Encoders of the types image_io.h's ImageWriteProblem accepts; false and the library's reason
// on failure. PNG through libpng at zlib `level`, or negative, the fastest: the Sub filter (as
// OpenCV's default) and libdeflate's level 1; EXR with ZIP compression.
bool EncodePng(const cv::Mat& image, int level, std::vector<std::uint8_t>* bytes,
               std::string* problem);
bool EncodeJpeg(const cv::Mat& image, int quality, std::vector<std::uint8_t>* bytes,
                std::string* problem);
bool WriteExr(const cv::Mat& image, const std::string& path, std::string* problem);

}  // namespace floorbench::codecs
