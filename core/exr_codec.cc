// OpenEXR through its own library (the C++ API, which throws on corrupt files).
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>

#include <algorithm>
#include <exception>

#include "core/image_codecs.h"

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
  const int channels = image.channels();
  static const char* const kGrey[] = {"Y"};
  static const char* const kColour[] = {"B", "G", "R", "A"};
  const char* const* names = channels == 1 ? kGrey : kColour;
  try {
    const cv::Mat pixels = image.isContinuous() ? image : image.clone();
    Imf::Header header(pixels.cols, pixels.rows);
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::FrameBuffer frame;
    for (int i = 0; i < channels; ++i) {
      header.channels().insert(names[i], Imf::Channel(Imf::FLOAT));
      frame.insert(names[i],
                   Imf::Slice(Imf::FLOAT, const_cast<char*>(pixels.ptr<char>()) + i * sizeof(float),
                              pixels.elemSize(), pixels.step[0]));
    }
    Imf::OutputFile file(path.c_str(), header);
    file.setFrameBuffer(frame);
    file.writePixels(pixels.rows);
    return true;
  } catch (const std::exception& e) {
    *problem = e.what();
    return false;
  }
}

}  // namespace floorbench::codecs
