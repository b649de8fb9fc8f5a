#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core/persistence.hpp>
#include <regex>
#include <string_view>
#include <vector>

#include "core/depth_io.h"

// The checks every OpenCV FileStorage reader makes before OpenCV parses (core/depth_io.h).
namespace floorbench {
namespace {

// FileStorage's parse errors carry "PATH(LINE): PROBLEM" in func: "line LINE: PROBLEM".
std::string ParseProblem(const cv::Exception& e, const std::string& path) {
  const std::string& where = e.func;
  const std::size_t close = where.find("): ", path.size());
  if (where.rfind(path + "(", 0) != 0 || close == std::string::npos) return e.err;
  return "line " + where.substr(path.size() + 1, close - path.size() - 1) + ": " +
         where.substr(close + 3);
}

}  // namespace

void CheckTextFile(const std::string& path) {
  if (!IsRegularFile(path)) throw InputError(path + ": file not found");
  if (std::filesystem::file_size(path) == 0) throw InputError(path + ": empty file");
  std::ifstream in(path, std::ios::binary);
  char buffer[4096];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    if (std::memchr(buffer, '\0', static_cast<std::size_t>(in.gcount())) != nullptr) {
      throw InputError(path + ": not a text file (it holds NUL bytes)");
    }
  }
}

namespace {

constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

bool IsXmlSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// The line (from 1) of text[at].
long LineOf(const std::string& text, std::size_t at) {
  return 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
}

// A cursor over an XML file's text whose failures name the file and the line.
struct XmlCursor {
  const std::string& text;
  const std::string& path;
  std::size_t at;

  [[noreturn]] void Fail(const std::string& problem) const {
    throw InputError(path + ": not valid XML (line " + std::to_string(LineOf(text, at)) + ": " +
                     problem + ")");
  }
  bool Next(std::string_view s) {
    if (text.compare(at, s.size(), s) != 0) return false;
    at += s.size();
    return true;
  }
  bool SkipSpace() {
    const std::size_t from = at;
    while (at < text.size() && IsXmlSpace(text[at])) ++at;
    return at > from;
  }
  // A name as OpenCV's XML reader takes it: a letter or '_', then letters, digits, '_' or '-'.
  std::string_view Name(const char* what) {
    const auto alpha = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; };
    const auto alnum = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; };
    const std::size_t from = at;
    if (at < text.size() && (alpha(text[at]) || text[at] == '_')) ++at;
    while (at > from && at < text.size() &&
           (alnum(text[at]) || text[at] == '_' || text[at] == '-')) {
      ++at;
    }
    if (at == from) Fail(std::string("a malformed ") + what);
    return std::string_view(text).substr(from, at - from);
  }
};

// std::regex recurses once a character, so it only ever sees a declaration's first 1024.
void CheckXmlDeclaration(XmlCursor& c) {
  static const std::regex kDeclaration(
      R"(<\?xml(\s+[A-Za-z_:][-A-Za-z0-9_:.]*\s*=\s*("[^"<>]*"|'[^'<>]*'))+\s*\?>)");
  const std::size_t end = c.text.find("?>", c.at);
  if (end == std::string::npos || end + 2 - c.at > 1024 ||
      !std::regex_match(c.text.begin() + static_cast<long>(c.at),
                        c.text.begin() + static_cast<long>(end + 2), kDeclaration)) {
    c.Fail("a malformed <?xml ...?> declaration");
  }
  c.at = end + 2;
}

// After "<NAME": attributes NAME="VALUE" or NAME='VALUE', then ">" (OpenCV reads no empty tags).
void CheckXmlTagRest(XmlCursor& c) {
  while (true) {
    const bool space = c.SkipSpace();
    if (c.Next(">")) return;
    if (c.at >= c.text.size()) c.Fail("the file ends inside a tag");
    if (c.Next("/>")) c.Fail("an empty tag <.../>, which OpenCV does not read");
    if (!space) c.Fail("a malformed tag");
    c.Name("attribute name");
    c.SkipSpace();
    if (!c.Next("=")) c.Fail("an attribute without '=' and a value");
    c.SkipSpace();
    const char quote = c.at < c.text.size() ? c.text[c.at] : '\0';
    if (quote != '"' && quote != '\'') c.Fail("an attribute value not in quotes");
    const std::size_t close = c.text.find_first_of(std::string{quote, '<'}, c.at + 1);
    if (close == std::string::npos || c.text[close] == '<') c.Fail("an unclosed attribute value");
    c.at = close + 1;
  }
}

// OpenCV's readers take a lone CR for a line end and drop the rest of the line; inside an XML
// tag that leaves its reader at a null pointer (intrinsics/opencv_xml_lone_cr_segv).
void CheckLineEnds(const std::string& text, const std::string& path) {
  for (std::size_t at = text.find('\r'); at != std::string::npos; at = text.find('\r', at + 1)) {
    if (at + 1 == text.size() || text[at + 1] != '\n') {
      throw InputError(path + ": line " + std::to_string(LineOf(text, at)) +
                       " ends in a carriage return without a line feed");
    }
  }
}

// After the "%YAML:1.x" directive (a malformed one never returns, reference_curve/
// opencv_yaml_directive_hang), a document marker "---" or "..." must stand alone on its line, and
// after "..." only a new "---" may follow: otherwise OpenCV can loop forever
// (reference_curve/opencv_yaml_marker_content_hang, opencv_yaml_after_document_end_hang).
void CheckYamlMarkup(const std::string& text, const std::string& path, std::size_t start) {
  static const std::regex kDirective(R"(%YAML[: ]1\.[0-9]+[ \t\r]*)");
  const std::size_t line_end = std::min(text.find('\n', start), text.size());
  if (line_end - start > 256 ||
      !std::regex_match(text.begin() + static_cast<long>(start),
                        text.begin() + static_cast<long>(line_end), kDirective)) {
    throw InputError(path + ": not valid YAML (a malformed %YAML directive)");
  }
  const auto fail = [&](std::size_t at, const std::string& problem) {
    throw InputError(path + ": not valid YAML (line " + std::to_string(LineOf(text, at)) + ": " +
                     problem + ")");
  };
  bool ended = false;  // after "...", before the next "---"
  for (std::size_t at = start; at < text.size();) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string_view line = std::string_view(text).substr(at, end - at);
    const bool marker = line.starts_with("---") || line.starts_with("...");
    if (marker && line.find_first_not_of(" \t\r", 3) != std::string_view::npos) {
      fail(at, "content after the document marker " + std::string(line.substr(0, 3)));
    }
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (ended && !marker && first != std::string_view::npos && line[first] != '#') {
      fail(at, "content after the document end marker ... without a new ---");
    }
    if (marker) ended = line.starts_with("...");
    at = end + 1;
  }
}

// OpenCV's XML reader dereferences null on markup it should refuse (tests/fuzz/regressions:
// a malformed declaration, the first or a later one, or attribute), so an XML file reaches it only
// well formed: declarations, comments, nested tags with quoted attributes, and text.
void CheckXmlMarkup(const std::string& text, const std::string& path, std::size_t start) {
  constexpr std::size_t kMaxDepth = 64;
  XmlCursor c{text, path, start};
  std::vector<std::string_view> open;
  for (c.at = text.find('<', c.at); c.at != std::string::npos; c.at = text.find('<', c.at)) {
    if (c.Next("<!--")) {
      const std::size_t end = text.find("-->", c.at);
      if (end == std::string::npos) c.Fail("a comment that never ends");
      c.at = end + 3;
    } else if (text.compare(c.at, 2, "<?") == 0) {
      CheckXmlDeclaration(c);
    } else if (c.Next("<!")) {
      c.Fail("a <!...> directive (DOCTYPE and CDATA are not supported)");
    } else if (c.Next("</")) {
      const std::string_view name = c.Name("closing tag");
      c.SkipSpace();
      if (!c.Next(">")) c.Fail("a closing tag without '>'");
      if (open.empty() || open.back() != name) {
        c.Fail("</" + std::string(name) + "> closes no open tag of that name");
      }
      open.pop_back();
    } else {
      c.Next("<");
      const std::string_view name = c.Name("tag");
      CheckXmlTagRest(c);
      open.push_back(name);
      if (open.size() > kMaxDepth) c.Fail("tags nested more than 64 deep");
    }
  }
  c.at = text.size();
  if (!open.empty()) c.Fail("<" + std::string(open.back()) + "> is never closed");
}

// OpenCV picks the format by the first bytes after a UTF-8 byte-order mark, as these checks do.
void CheckStorageMarkup(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CheckLineEnds(text, path);
  std::size_t start = text.starts_with(kUtf8Bom) ? kUtf8Bom.size() : 0;
  start = text.find_first_not_of(" \t\r\n", start);
  if (start == std::string::npos) return;
  if (text.compare(start, 5, "%YAML") == 0) CheckYamlMarkup(text, path, start);
  if (text.compare(start, 5, "<?xml") == 0) CheckXmlMarkup(text, path, start);
}

// Every reader looks keys up with fs[key], which asserts (a cv::Exception, not a user's error)
// when a document's top level is a list or a scalar: a lookup of a key no file has tries them all.
void CheckTopLevelIsMap(const cv::FileStorage& fs, const std::string& path) {
  try {
    (void)fs["floorbench: no such key"];
  } catch (const cv::Exception&) {
    throw InputError(path + ": its top level is not a map of keys");
  }
}

}  // namespace

cv::FileStorage OpenStorageFile(const std::string& path, const std::string& what) {
  CheckTextFile(path);
  CheckStorageMarkup(path);
  cv::FileStorage fs;
  bool opened = false;
  try {
    opened = fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot be parsed as " + what + " (" + ParseProblem(e, path) + ")");
  } catch (const std::exception& e) {  // OpenCV's YAML reader lets std::length_error through
    throw InputError(path + ": cannot be parsed as " + what + " (" + e.what() + ")");
  }
  if (!opened) throw InputError(path + ": cannot be parsed");
  CheckTopLevelIsMap(fs, path);
  return fs;
}

cv::FileStorage OpenJsonFile(const std::string& path) {
  CheckTextFile(path);
  CheckStorageMarkup(path);
  cv::FileStorage fs;
  bool opened = false;
  try {
    opened = fs.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": not a valid JSON object (" + ParseProblem(e, path) + ")");
  } catch (const std::exception& e) {
    throw InputError(path + ": not a valid JSON object (" + e.what() + ")");
  }
  if (!opened) throw InputError(path + ": cannot be read");
  CheckTopLevelIsMap(fs, path);
  return fs;
}

}  // namespace floorbench
