#include "tests/fuzz/fuzz_input.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>

namespace floorbench::fuzz {
namespace {

namespace fs = std::filesystem;

const fs::path& Scratch() {
  static const ProcessFolder folder("floorbench_fuzz");
  return folder.path();
}

void WriteBytes(const fs::path& path, const char* data, std::size_t size) {
  std::ofstream(path, std::ios::binary).write(data, static_cast<std::streamsize>(size));
}

// A part's name is kept only when it stays inside the folder: at most one '/', no "..", no '\0'.
bool SafeName(const std::string& name) {
  if (name.empty() || name.size() > 64 || name.front() == '/' || name.back() == '/') return false;
  if (std::count(name.begin(), name.end(), '/') > 1 || name.find("..") != std::string::npos) {
    return false;
  }
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' ||
           c == '/';
  });
}

void WritePart(const fs::path& folder, const std::string& header, std::string content) {
  std::string name = header;
  std::optional<std::size_t> padded;
  const std::size_t space = header.find(' ');
  if (space != std::string::npos) {
    name = header.substr(0, space);
    const std::string size = header.substr(space + 1);
    if (size.empty() || size.size() > 8 || !std::all_of(size.begin(), size.end(), ::isdigit))
      return;
    padded = std::min<std::size_t>(std::stoul(size), kMaxPartSize);
    if (*padded < content.size()) content.resize(*padded);
  }
  if (!SafeName(name)) return;
  const fs::path path = folder / name;
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec || fs::is_directory(path)) return;
  WriteBytes(path, content.data(), content.size());
  // Zeros by extending the file (a hole on tmpfs): a raw frame's 600 kB is not written per input.
  if (padded && *padded > content.size()) fs::resize_file(path, *padded, ec);
}

}  // namespace

ProcessFolder::ProcessFolder(const std::string& prefix)
    : path_(fs::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()))) {
  fs::remove_all(path_);
  fs::create_directories(path_);
}

ProcessFolder::~ProcessFolder() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string FreshFolder() {
  const fs::path dir = Scratch() / "in";
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string WriteInput(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const fs::path path = fs::path(FreshFolder()) / name;
  WriteBytes(path, reinterpret_cast<const char*>(data), size);
  return path.string();
}

std::string WriteFolder(const std::uint8_t* data, std::size_t size, const std::string& first_name) {
  const std::string folder = FreshFolder();
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const std::string marker(kPartMarker);
  std::size_t at = bytes.find(marker);
  if (at != 0) WritePart(folder, first_name, bytes.substr(0, at));  // a seed may leave it out
  while (at != std::string::npos) {
    const std::size_t name_begin = at + marker.size();
    const std::size_t name_end = bytes.find('\n', name_begin);
    if (name_end == std::string::npos) break;
    at = bytes.find(marker, name_end);
    const std::size_t content_end = at == std::string::npos ? bytes.size() : at;
    WritePart(folder, bytes.substr(name_begin, name_end - name_begin),
              bytes.substr(name_end + 1, content_end - name_end - 1));
  }
  return folder;
}

std::string Pack(const std::vector<std::pair<std::string, std::string>>& files) {
  std::string out;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (i > 0) out += kPartMarker + files[i].first + "\n";
    out += files[i].second;
  }
  return out;
}

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Abort("seed file missing", path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string RepoFile(const std::string& relative) {
  return FileBytes((fs::path(FLOORBENCH_SOURCE_DIR) / relative).string());
}

std::vector<std::pair<std::string, std::string>> FolderFiles(const std::string& folder) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(folder)) {
    if (!e.is_regular_file()) continue;
    files.emplace_back(fs::relative(e.path(), folder).string(), FileBytes(e.path().string()));
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string& LastRefusal() {
  static std::string message;
  return message;
}

void Abort(const char* what, const std::string& message) {
  std::fprintf(stderr, "floorbench fuzz: %s: [%s]\n", what, message.c_str());
  std::abort();
}

}  // namespace floorbench::fuzz
