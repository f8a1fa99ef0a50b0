// Replays a fuzz corpus through the fuzz target with the normal compiler: every file in the
// directories (or files) given must pass without a crash. The ctest of the fuzz label.
#include <dirent.h>
#include <sys/stat.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

int replay(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "replay: cannot read %s\n", path.c_str());
    return 1;
  }
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
  LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int files = 0;
  for (int i = 1; i < argc; ++i) {
    struct stat info;
    if (::stat(argv[i], &info) != 0) {
      std::fprintf(stderr, "replay: %s does not exist\n", argv[i]);
      return 1;
    }
    if (!S_ISDIR(info.st_mode)) {
      if (replay(argv[i]) != 0) return 1;
      ++files;
      continue;
    }
    DIR* dir = ::opendir(argv[i]);
    while (dirent* entry = dir ? ::readdir(dir) : nullptr) {
      if (entry->d_name[0] == '.') continue;
      if (replay(std::string(argv[i]) + "/" + entry->d_name) != 0) return 1;
      ++files;
    }
    if (dir) ::closedir(dir);
  }
  std::printf("replayed %d inputs\n", files);
  return files > 0 ? 0 : 1;
}
