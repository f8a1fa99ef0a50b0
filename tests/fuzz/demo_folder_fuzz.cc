// libFuzzer target for the demonstration folder reader. The input is a folder: byte 0 holds the
// action count (1 + its low 4 bits) and which files exist (bit 4: no frames.npy, bit 5: no
// actions.npy; bit 6: the folder given with a trailing '/'; bit 7: an episode_starts.npy), bytes
// 1..4 the length of frames.npy and, with bit 7, bytes 5..8 that of actions.npy (little-endian,
// each cut to what is left), then frames.npy, then actions.npy, then episode_starts.npy (the
// rest; without bit 7, actions.npy is the rest). The files are written into a temporary folder of
// this process and read back with check_demo_folder, load_demo_folder and
// load_demo_episode_starts. What the check accepts must hold its pairs exactly, name the files'
// true CRC32s and pair and episode counts, and load into exactly that many pairs (never fewer)
// as the same pixels, in-range actions and the file's own starts (the first 0, each after the
// one before and below the pair count) as per-pair flags. Inputs without bit 7 mean what they
// meant before the third file, so the older seeds stay as they were.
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
#include "runtime/environment.h"
#include "runtime/host/demo_folder.h"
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
  ::unlink((dir + "/" + rls::kDemoEpisodesFile).c_str());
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

// Little-endian length at data[at..at+4), cut to the `left` bytes there are.
size_t length_at(const uint8_t* data, size_t at, size_t left) {
  const size_t n = data[at] | size_t{data[at + 1]} << 8 | size_t{data[at + 2]} << 16 |
                   size_t{data[at + 3]} << 24;
  return n < left ? n : left;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 5) return 0;
  const int actions = 1 + (data[0] & 15);
  const bool has_frames = (data[0] & 0x10) == 0;
  const bool has_actions = (data[0] & 0x20) == 0;
  const bool slash = (data[0] & 0x40) != 0;
  const bool has_episodes = (data[0] & 0x80) != 0;
  const size_t lengths = has_episodes ? 9 : 5;
  if (size < lengths) return 0;
  const size_t frames_size = length_at(data, 1, size - lengths);
  const uint8_t* frames = data + lengths;
  const uint8_t* action_bytes = frames + frames_size;
  const size_t after_frames = size - lengths - frames_size;
  const size_t actions_size = has_episodes ? length_at(data, 5, after_frames) : after_frames;
  const uint8_t* episode_bytes = action_bytes + actions_size;
  const size_t episodes_size = after_frames - actions_size;
  const std::string& dir = folder();
  put_file(dir + "/" + rls::kDemoFramesFile, frames, frames_size, has_frames);
  put_file(dir + "/" + rls::kDemoActionsFile, action_bytes, actions_size, has_actions);
  put_file(dir + "/" + rls::kDemoEpisodesFile, episode_bytes, episodes_size, has_episodes);
  const std::string given = slash ? dir + "/" : dir;

  int64_t header_pairs = 0;
  const bool headers_ok = rls::read_demo_pairs(given.c_str(), &header_pairs).ok();
  rls::DemoFolder checked;
  if (!rls::check_demo_folder(given.c_str(), actions, &checked).ok()) {
    // Nothing checked, nothing to load.
    std::vector<uint8_t> frame(rls::kFrameBytes);
    int32_t action = 0;
    uint8_t start = 0;
    require(!rls::load_demo_folder(rls::DemoFolder(), actions, frame.data(), &action, 1).ok());
    require(!rls::load_demo_episode_starts(rls::DemoFolder(), &start, 1).ok());
    return 0;
  }
  require(has_frames && has_actions && headers_ok && header_pairs == checked.pairs);
  require(checked.pairs >= 1 && checked.pairs <= rls::kMaxDemoPairs);
  require(std::strcmp(checked.dir, given.c_str()) == 0);
  require(checked.frames_crc32 == rls::crc32(frames, frames_size));
  require(checked.actions_crc32 == rls::crc32(action_bytes, actions_size));
  require(checked.has_episodes == has_episodes);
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

  // One byte more than the pairs, to see that loading writes none past them.
  std::vector<uint8_t> flags(pairs + 1, 0xAA);
  if (!has_episodes) {
    require(checked.episodes == 0 && checked.episodes_path[0] == '\0');
    require(!rls::load_demo_episode_starts(checked, flags.data(), checked.pairs).ok());
    return 0;
  }
  require(checked.episodes >= 1 && checked.episodes <= checked.pairs);
  require(checked.episodes_crc32 == rls::crc32(episode_bytes, episodes_size));
  require(std::strcmp(checked.episodes_path,
                      (given + (slash ? "" : "/") + rls::kDemoEpisodesFile).c_str()) == 0);
  // The starts as this target reads the file itself: whole, then held to what a start must be.
  rls::BufferSource starts_source(episode_bytes, episodes_size);
  rls::NpyHeader starts_header;
  require(rls::read_npy_header(starts_source, &starts_header).ok());
  require(starts_header.rank == 1 &&
          starts_header.shape[0] == static_cast<uint64_t>(checked.episodes) &&
          starts_header.data_offset + starts_header.data_bytes == episodes_size);
  std::vector<int32_t> starts(static_cast<size_t>(checked.episodes));
  require(rls::npy_read_integers(starts_source, starts_header, starts.size(), 0, checked.pairs - 1,
                                 starts.data())
              .ok());
  require(starts[0] == 0);
  for (size_t k = 1; k < starts.size(); ++k)
    require(starts[k] > starts[k - 1]);
  if (pairs > 1) {
    require(!rls::load_demo_episode_starts(checked, flags.data(), checked.pairs - 1).ok());
  }
  require(rls::load_demo_episode_starts(checked, flags.data(), checked.pairs).ok());
  require(flags[pairs] == 0xAA);
  size_t next = 0;
  for (size_t i = 0; i < pairs; ++i) {
    const bool starts_here = next < starts.size() && static_cast<size_t>(starts[next]) == i;
    require(flags[i] == (starts_here ? 1 : 0));
    next += starts_here ? 1 : 0;
  }
  require(next == starts.size());
  return 0;
}
