// Replays a fuzz corpus through the fuzz target with the normal compiler: every file in the
// directories (or files) given must pass without a crash. The ctest of the fuzz label. Every
// input is read before the first runs, since a target may change the working directory.
#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

struct Input {
  std::string path;
  std::vector<uint8_t> bytes;
};

bool read(const std::string& path, std::vector<Input>* inputs) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "replay: cannot read %s\n", path.c_str());
    return false;
  }
  inputs->push_back({path, std::vector<uint8_t>((std::istreambuf_iterator<char>(in)),
                                                std::istreambuf_iterator<char>())});
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Input> inputs;
  for (int i = 1; i < argc; ++i) {
    struct stat info;
    if (::stat(argv[i], &info) != 0) {
      std::fprintf(stderr, "replay: %s does not exist\n", argv[i]);
      return 1;
    }
    if (!S_ISDIR(info.st_mode)) {
      if (!read(argv[i], &inputs)) return 1;
      continue;
    }
    std::vector<std::string> names;
    DIR* dir = ::opendir(argv[i]);
    while (dirent* entry = dir ? ::readdir(dir) : nullptr) {
      if (entry->d_name[0] != '.') names.push_back(entry->d_name);
    }
    if (dir) ::closedir(dir);
    std::sort(names.begin(), names.end());
    for (const std::string& name : names) {
      if (!read(std::string(argv[i]) + "/" + name, &inputs)) return 1;
    }
  }
  for (const Input& input : inputs) {
    // Named before it runs: a crash leaves the culprit as the last line.
    std::fprintf(stderr, "replay: %s\n", input.path.c_str());
    LLVMFuzzerTestOneInput(input.bytes.data(), input.bytes.size());
  }
  std::printf("replayed %zu inputs\n", inputs.size());
  return inputs.empty() ? 1 : 0;
}
