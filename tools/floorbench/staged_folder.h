// Output folders that appear whole or not at all: files are written to a hidden sibling folder
// and moved into place only when the whole job has succeeded.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

#include "core/types.h"

namespace floorbench::cli {

class StagedFolder {
 public:
  // "out/" names the folder "out": a trailing slash must not put the staging inside it.
  explicit StagedFolder(const std::string& final_path)
      : final_(std::filesystem::path(final_path).lexically_normal()) {
    if (final_.filename().empty()) final_ = final_.parent_path();
    const std::filesystem::path p = std::filesystem::absolute(final_);
    staging_ =
        p.parent_path() / ("." + p.filename().string() + ".partial-" + std::to_string(::getpid()));
    std::error_code ec;
    std::filesystem::create_directories(staging_, ec);
    if (ec) throw InputError(final_path + ": cannot create output folder (" + ec.message() + ")");
  }
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;
  ~StagedFolder() {
    std::error_code ec;
    if (!committed_) std::filesystem::remove_all(staging_, ec);
  }

  std::string Path(const std::string& name) const { return (staging_ / name).string(); }
  std::string Dir() const { return staging_.string(); }

  void Commit() {
    std::error_code ec;
    // One rename when the target is free: a kill leaves the whole folder or none of it.
    if (std::filesystem::is_directory(final_, ec) && std::filesystem::is_empty(final_, ec)) {
      std::filesystem::remove(final_, ec);
    }
    if (!std::filesystem::exists(final_, ec)) {
      std::filesystem::rename(staging_, final_, ec);
      if (!ec) {
        committed_ = true;
        return;
      }
    }
    std::filesystem::create_directories(final_, ec);
    if (ec) throw InputError(final_.string() + ": cannot create output folder");
    for (const auto& entry : std::filesystem::directory_iterator(staging_)) {
      std::filesystem::rename(entry.path(), final_ / entry.path().filename(), ec);
      if (ec)
        throw InputError((final_ / entry.path().filename()).string() + ": cannot be moved in");
    }
    std::filesystem::remove_all(staging_, ec);
    committed_ = true;
  }

 private:
  std::filesystem::path final_, staging_;
  bool committed_ = false;
};

}  // namespace floorbench::cli
