// JPEG through libjpeg-turbo. Errors arrive by longjmp: the functions that call libjpeg keep no
// C++ object with a destructor in their frame and write only through pointers they are given.
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
// jpeglib.h needs size_t and FILE declared before it.
#include <jpeglib.h>

#include "core/image_codecs.h"

namespace floorbench::codecs {
namespace {

struct ErrorManager {
  jpeg_error_mgr library;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void OnError(j_common_ptr cinfo) {
  auto* errors = reinterpret_cast<ErrorManager*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, errors->message);
  std::longjmp(errors->jump, 1);
}
// Warnings (a few bytes of junk before a marker, common in camera files) keep the image, as
// OpenCV does; stderr stays quiet.
void OnMessage(j_common_ptr, int) {}

void UseErrors(ErrorManager* errors) {
  jpeg_std_error(&errors->library);
  errors->library.error_exit = OnError;
  errors->library.emit_message = OnMessage;
  errors->message[0] = '\0';
}

bool DecodeInto(std::FILE* file, bool colour, cv::Mat* image, ErrorManager* errors) {
  jpeg_decompress_struct cinfo;
  cinfo.err = &errors->library;
  if (setjmp(errors->jump)) {
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_stdio_src(&cinfo, file);
  jpeg_read_header(&cinfo, TRUE);
  cinfo.out_color_space = colour || cinfo.num_components > 1 ? JCS_EXT_BGR : JCS_GRAYSCALE;
  jpeg_start_decompress(&cinfo);
  image->create(static_cast<int>(cinfo.output_height), static_cast<int>(cinfo.output_width),
                CV_8UC(cinfo.output_components));
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = image->ptr(static_cast<int>(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return true;
}

// What jpeg_mem_dest fills: the caller frees `data` (malloc'd by libjpeg) in every case.
struct Encoded {
  unsigned char* data = nullptr;
  unsigned long size = 0;
};

bool EncodeInto(const cv::Mat& image, int quality, Encoded* out, ErrorManager* errors) {
  jpeg_compress_struct cinfo;
  cinfo.err = &errors->library;
  if (setjmp(errors->jump)) {
    jpeg_destroy_compress(&cinfo);
    return false;
  }
  jpeg_create_compress(&cinfo);
  jpeg_mem_dest(&cinfo, &out->data, &out->size);
  cinfo.image_width = static_cast<JDIMENSION>(image.cols);
  cinfo.image_height = static_cast<JDIMENSION>(image.rows);
  cinfo.input_components = image.channels();
  cinfo.in_color_space = image.channels() == 1 ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, quality, TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(image.ptr(static_cast<int>(cinfo.next_scanline)));
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  jpeg_destroy_compress(&cinfo);
  return true;
}

}  // namespace

cv::Mat DecodeJpeg(const std::string& path, bool colour, std::string* problem) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) {
    *problem = std::strerror(errno);
    return {};
  }
  cv::Mat image;
  ErrorManager errors;
  UseErrors(&errors);
  const bool ok = DecodeInto(file, colour, &image, &errors);
  std::fclose(file);
  if (ok) return image;
  *problem = errors.message;
  return {};
}

bool EncodeJpeg(const cv::Mat& image, int quality, std::vector<std::uint8_t>* bytes,
                std::string* problem) {
  Encoded out;
  ErrorManager errors;
  UseErrors(&errors);
  const bool ok = EncodeInto(image, quality, &out, &errors);
  const std::unique_ptr<unsigned char, void (*)(void*)> owned(out.data, std::free);
  if (!ok) {
    *problem = errors.message;
    return false;
  }
  bytes->assign(out.data, out.data + out.size);
  return true;
}

}  // namespace floorbench::codecs
