// libFuzzer target for the demonstration folder reader. The input is a folder: byte 0 holds the
// action count (1 + its low 4 bits) and which files exist (bit 4: no frames.npy, bit 5: no
// actions.npy; bit 6: the folder given with a trailing '/'), bytes 1..4 the length of frames.npy
// (little-endian, cut to what is left), then frames.npy, then actions.npy (the rest). Both are
// written into a temporary folder of this process and read back with check_demo_folder and
// load_demo_folder. What the check accepts must hold its pairs exactly, name the files' true
// CRC32s and pair count, and load into exactly that many pairs (never fewer) as the same pixels
// and in-range actions.
#include <fcntl.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "runtime/byte_stream.h"
#include "runtime/crc32.h"
#include "runtime/demo_folder.h"
#include "runtime/environment.h"
#include "runtime/npy_file.h"

namespace {

void require(bool condition) {
  if (!condition) __builtin_trap();
}

void remove_folder();

// One folder per process, made at the first input, reused, and removed at exit.
const std::string& folder() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern =
        std::string(tmp != nullptr && tmp[0] != '\0' ? tmp : "/tmp") + "/rls_demo_fuzz_XXXXXX";
    if (::mkdtemp(&pattern[0]) == nullptr) std::abort();
    return pattern;
  }();
  static const bool cleanup = (std::atexit(remove_folder), true);
  (void)cleanup;
  return dir;
}

void remove_folder() {
  const std::string& dir = folder();
  ::unlink((dir + "/" + rls::kDemoFramesFile).c_str());
  ::unlink((dir + "/" + rls::kDemoActionsFile).c_str());
  ::rmdir(dir.c_str());
}

void put_file(const std::string& path, const uint8_t* data, size_t size, bool exists) {
  ::unlink(path.c_str());
  if (!exists) return;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0) std::abort();
  for (size_t done = 0; done < size;) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n <= 0) std::abort();
    done += static_cast<size_t>(n);
  }
  ::close(fd);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 5) return 0;
  const int actions = 1 + (data[0] & 15);
  const bool has_frames = (data[0] & 0x10) == 0;
  const bool has_actions = (data[0] & 0x20) == 0;
  const bool slash = (data[0] & 0x40) != 0;
  size_t frames_size =
      data[1] | size_t{data[2]} << 8 | size_t{data[3]} << 16 | size_t{data[4]} << 24;
  const uint8_t* frames = data + 5;
  if (frames_size > size - 5) frames_size = size - 5;
  const uint8_t* action_bytes = frames + frames_size;
  const size_t actions_size = size - 5 - frames_size;
  const std::string& dir = folder();
  put_file(dir + "/" + rls::kDemoFramesFile, frames, frames_size, has_frames);
  put_file(dir + "/" + rls::kDemoActionsFile, action_bytes, actions_size, has_actions);
  const std::string given = slash ? dir + "/" : dir;

  int64_t header_pairs = 0;
  const bool headers_ok = rls::read_demo_pairs(given.c_str(), &header_pairs).ok();
  rls::DemoFolder checked;
  if (!rls::check_demo_folder(given.c_str(), actions, &checked).ok()) {
    // Nothing checked, nothing to load.
    std::vector<uint8_t> frame(rls::kFrameBytes);
    int32_t action = 0;
    require(!rls::load_demo_folder(rls::DemoFolder(), actions, frame.data(), &action, 1).ok());
    return 0;
  }
  require(has_frames && has_actions && headers_ok && header_pairs == checked.pairs);
  require(checked.pairs >= 1 && checked.pairs <= rls::kMaxDemoPairs);
  require(std::strcmp(checked.dir, given.c_str()) == 0);
  require(checked.frames_crc32 == rls::crc32(frames, frames_size));
  require(checked.actions_crc32 == rls::crc32(action_bytes, actions_size));
  const size_t pairs = static_cast<size_t>(checked.pairs);

  // The frames file holds exactly its pairs' pixels after the header.
  rls::BufferSource source(frames, frames_size);
  rls::NpyHeader header;
  require(rls::read_npy_header(source, &header).ok());
  require(header.data_bytes == pairs * rls::kFrameBytes &&
          header.data_offset + header.data_bytes == frames_size);

  std::vector<uint8_t> pixels(pairs * rls::kFrameBytes);
  std::vector<int32_t> loaded(pairs);
  if (pairs > 1) {
    require(
        !rls::load_demo_folder(checked, actions, pixels.data(), loaded.data(), checked.pairs - 1)
             .ok());
  }
  require(
      rls::load_demo_folder(checked, actions, pixels.data(), loaded.data(), checked.pairs).ok());
  require(std::memcmp(pixels.data(), frames + header.data_offset, pixels.size()) == 0);
  for (int32_t a : loaded)
    require(a >= 0 && a < actions);
  return 0;
}
