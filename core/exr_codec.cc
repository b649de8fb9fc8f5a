// OpenEXR through its own library: reading by the C++ API, which throws on corrupt files; writing
// by the Core API with the ZIP chunks compressed by libdeflate, twice as fast as the C++ writer's
// zlib and per-line conversion.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <libdeflate.h>
#include <openexr.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <exception>
#include <memory>
#include <utility>

#include "core/image_codecs.h"
#include "core/vectorise.h"

namespace floorbench::codecs {
namespace {

// The channels read, in OpenCV's order: B, G, R (and A) of a colour file; else Y, or the only one.
std::vector<std::string> ChannelsToRead(const Imf::ChannelList& channels, std::string* problem) {
  std::vector<std::string> names;
  for (auto c = channels.begin(); c != channels.end(); ++c) {
    if (c.channel().xSampling != 1 || c.channel().ySampling != 1) {
      *problem = std::string("channel '") + c.name() + "' is subsampled (not supported)";
      return {};
    }
    names.emplace_back(c.name());
  }
  auto has = [&](const char* name) {
    return std::find(names.begin(), names.end(), name) != names.end();
  };
  if (has("R") && has("G") && has("B")) {
    std::vector<std::string> bgr = {"B", "G", "R"};
    if (has("A")) bgr.emplace_back("A");
    return bgr;
  }
  if (has("Y")) return {"Y"};
  if (names.size() == 1) return names;
  *problem = std::to_string(names.size()) +
             " channels, none of them Y and not R, G and B (a depth frame has one channel)";
  return {};
}

// ZIP compression's chunk: 16 scan lines.
constexpr int kZipLines = 16;

// The Core library's errors, kept for the caller instead of printed to stderr.
struct ExrError {
  std::string message;
};
void OnExrError(exr_const_context_t context, exr_result_t code, const char* message) {
  void* data = nullptr;
  if (exr_get_user_data(context, &data) != EXR_ERR_SUCCESS || data == nullptr) return;
  auto* error = static_cast<ExrError*>(data);
  if (error->message.empty())
    error->message = message != nullptr ? message : exr_get_default_error_message(code);
}

// Scan line Y as EXR stores it: each channel's samples in turn, in the file's channel order.
void PackLine(const cv::Mat& image, int y, const std::vector<std::pair<const char*, int>>& order,
              std::uint8_t* out) {
  const float* row = image.ptr<float>(y);
  const int channels = image.channels();
  if (channels == 1) {
    std::memcpy(out, row, image.cols * sizeof(float));
    return;
  }
  for (const auto& [name, index] : order) {
    for (int x = 0; x < image.cols; ++x, out += sizeof(float))
      std::memcpy(out, &row[x * channels + index], sizeof(float));
  }
}

// OpenEXR's ZIP filter (ImfZip.cpp): even bytes, then odd ones, into `split`; then each byte as
// the difference from the one before plus 128, into `out`.
FLOORBENCH_KERNEL void ZipPredict(const std::uint8_t* __restrict raw, std::size_t size,
                                  std::uint8_t* __restrict split, std::uint8_t* __restrict out) {
  const std::size_t half = (size + 1) / 2;
  for (std::size_t i = 0; i < size / 2; ++i) {
    split[i] = raw[2 * i];
    split[half + i] = raw[2 * i + 1];
  }
  if (size % 2 == 1) split[half - 1] = raw[size - 1];
  if (size > 0) out[0] = split[0];
  for (std::size_t i = 1; i < size; ++i)
    out[i] = static_cast<std::uint8_t>(split[i] - split[i - 1] + 128);
}

}  // namespace

cv::Mat DecodeExr(const std::string& path, std::string* problem) {
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i window = file.header().dataWindow();
    const std::vector<std::string> names = ChannelsToRead(file.header().channels(), problem);
    if (names.empty()) return {};
    const int width = window.max.x - window.min.x + 1, height = window.max.y - window.min.y + 1;
    cv::Mat image(height, width, CV_32FC(static_cast<int>(names.size())));
    const std::size_t pixel = image.elemSize(), row = image.step[0];
    Imf::FrameBuffer frame;
    for (std::size_t i = 0; i < names.size(); ++i) {
      frame.insert(names[i],
                   Imf::Slice::Make(Imf::FLOAT, image.ptr<float>() + i, window, pixel, row));
    }
    file.setFrameBuffer(frame);
    file.readPixels(window.min.y, window.max.y);
    return image;
  } catch (const std::exception& e) {
    *problem = e.what();
    return {};
  }
}

bool WriteExr(const cv::Mat& image, const std::string& path, std::string* problem) {
  static_assert(std::endian::native == std::endian::little, "EXR's floats are little-endian");
  ExrError error;
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = OnExrError;
  init.user_data = &error;
  exr_context_t context = nullptr;
  const auto fail = [&](exr_result_t code) {
    *problem = !error.message.empty() ? error.message : exr_get_default_error_message(code);
    if (context != nullptr) exr_finish(&context);  // WriteImageAtomic removes the temporary file
    return false;
  };
  exr_result_t r = exr_start_write(&context, path.c_str(), EXR_WRITE_FILE_DIRECTLY, &init);
  if (r != EXR_ERR_SUCCESS) return fail(r);
  // The file's channels, sorted by name as EXR stores them, and each one's OpenCV channel.
  const int channels = image.channels();
  const std::vector<std::pair<const char*, int>> order =
      channels == 1 ? std::vector<std::pair<const char*, int>>{{"Y", 0}}
      : channels == 3
          ? std::vector<std::pair<const char*, int>>{{"B", 0}, {"G", 1}, {"R", 2}}
          : std::vector<std::pair<const char*, int>>{{"A", 3}, {"B", 0}, {"G", 1}, {"R", 2}};
  int part = 0;
  if ((r = exr_add_part(context, nullptr, EXR_STORAGE_SCANLINE, &part)) != EXR_ERR_SUCCESS ||
      (r = exr_initialize_required_attr_simple(context, part, image.cols, image.rows,
                                               EXR_COMPRESSION_ZIP)) != EXR_ERR_SUCCESS)
    return fail(r);
  for (const auto& [name, index] : order) {
    r = static_cast<exr_result_t>(
        exr_add_channel(context, part, name, EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, 1, 1));
    if (r != EXR_ERR_SUCCESS) return fail(r);
  }
  if ((r = exr_write_header(context)) != EXR_ERR_SUCCESS) return fail(r);
  const std::unique_ptr<libdeflate_compressor, void (*)(libdeflate_compressor*)> compressor(
      libdeflate_alloc_compressor(1), libdeflate_free_compressor);
  if (!compressor) return fail(EXR_ERR_OUT_OF_MEMORY);
  const std::size_t line_bytes = static_cast<std::size_t>(image.cols) * channels * sizeof(float);
  std::vector<std::uint8_t> raw(kZipLines * line_bytes), split(raw.size()), shuffled(raw.size());
  std::vector<std::uint8_t> compressed(
      libdeflate_zlib_compress_bound(compressor.get(), raw.size()));
  for (int y = 0; y < image.rows; y += kZipLines) {
    const int lines = std::min(kZipLines, image.rows - y);
    for (int l = 0; l < lines; ++l) PackLine(image, y + l, order, &raw[l * line_bytes]);
    const std::size_t size = lines * line_bytes;
    ZipPredict(raw.data(), size, split.data(), shuffled.data());
    const std::size_t packed = libdeflate_zlib_compress(compressor.get(), shuffled.data(), size,
                                                        compressed.data(), compressed.size());
    // A chunk that does not shrink is stored as it is, which the reader tells by its size.
    const bool smaller = packed > 0 && packed < size;
    r = exr_write_scanline_chunk(context, part, y, smaller ? compressed.data() : raw.data(),
                                 smaller ? packed : size);
    if (r != EXR_ERR_SUCCESS) return fail(r);
  }
  if ((r = exr_finish(&context)) != EXR_ERR_SUCCESS) {
    context = nullptr;
    return fail(r);
  }
  return true;
}

}  // namespace floorbench::codecs
