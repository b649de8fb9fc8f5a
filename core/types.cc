#include "core/types.h"

#include <malloc.h>

#include <algorithm>
#include <cctype>

namespace floorbench {

std::string AsciiLower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

void KeepFreedMemoryMapped() {
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

std::string_view LabelName(Label label) {
  switch (label) {
    case Label::kInvalid:
      return "invalid";
    case Label::kGround:
      return "ground";
    case Label::kObstacle:
      return "obstacle";
    case Label::kDropOff:
      return "drop_off";
  }
  return "unknown";
}

std::optional<Label> ParseLabelName(std::string_view name) {
  for (const Label label : {Label::kInvalid, Label::kGround, Label::kObstacle, Label::kDropOff}) {
    if (name == LabelName(label)) return label;
  }
  return std::nullopt;
}

std::string_view StatusName(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kNoValidDepth:
      return "no_valid_depth";
    case Status::kTooFewPoints:
      return "too_few_points";
    case Status::kFitFailed:
      return "fit_failed";
    case Status::kNoGroundFound:
      return "no_ground_found";
    case Status::kDegenerate:
      return "degenerate";
  }
  return "unknown";
}

namespace {

std::string OneLine(const std::string& message) {
  std::string out;
  out.reserve(message.size());
  for (const char c : message) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (u < 0x20 || u == 0x7f) {
      static const char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

InputError::InputError(const std::string& message) : std::runtime_error(OneLine(message)) {}

std::filesystem::file_type PathType(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found) return status.type();
  if (ec) throw InputError(path.string() + ": " + ec.message());
  return status.type();
}

}  // namespace floorbench
