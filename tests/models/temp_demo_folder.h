// A fresh folder under the test's temporary directory for a recorded demonstration folder
// (frames.npy, actions.npy, episode_starts.npy), removed with what the test wrote. Shared by the
// learning tests that train P from recorded files.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "runtime/host/demo_folder.h"

namespace rls::models {

class TempDemoFolder {
 public:
  explicit TempDemoFolder(const char* prefix) {
    std::string pattern = testing::TempDir() + prefix + "_XXXXXX";
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    if (::mkdtemp(name.data()) != nullptr) path_ = name.data();
  }
  ~TempDemoFolder() {
    if (path_.empty()) return;
    std::remove((path_ + "/" + kDemoFramesFile).c_str());
    std::remove((path_ + "/" + kDemoActionsFile).c_str());
    std::remove((path_ + "/" + kDemoEpisodesFile).c_str());
    ::rmdir(path_.c_str());
  }
  TempDemoFolder(const TempDemoFolder&) = delete;
  TempDemoFolder& operator=(const TempDemoFolder&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace rls::models
