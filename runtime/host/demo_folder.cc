#include "runtime/host/demo_folder.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "runtime/checksum_stream.h"
#include "runtime/environment.h"
#include "runtime/host/posix_file.h"
#include "runtime/npy_file.h"

namespace rls {
namespace {

Status in_file(const char* name, const Status& status) {
  if (status.ok()) return status;
  return Status::Error(status.code(), "%s: %s", name, status.message());
}

void dtype_text(const NpyHeader& h, char* out, size_t size) {
  std::snprintf(out, size, "%c%c%u", h.byte_order, h.kind, h.item_bytes);
}

// One of the folder's files, open and read up to its data.
struct DemoFile {
  const char* name = nullptr;
  FileReader reader;
  ChecksumSource source{reader};
  NpyHeader header;

  Status open(const char* path, const char* file_name) {
    name = file_name;
    RLS_RETURN_IF_ERROR(in_file(name, reader.open(path)));
    return in_file(name, read_npy_header(source, &header));
  }
};

// The two headers: each array's dtype and shape, then the pair count they agree on, then the
// sizes (after the meaning, so that a wrong dtype is named as such, not as a wrong size).
Status check_headers(DemoFile& frames, DemoFile& actions, int64_t* pairs) {
  const NpyHeader& f = frames.header;
  const NpyHeader& a = actions.header;
  char dtype[16];
  char shape[160];
  if (f.kind != 'u' || f.item_bytes != 1) {
    dtype_text(f, dtype, sizeof(dtype));
    return Status::Error(StatusCode::kDataLoss,
                         "%s: dtype '%s', expected '|u1' (uint8 pixels, 0 = black)", frames.name,
                         dtype);
  }
  if (f.rank != 3 || f.shape[1] != kFrameSide || f.shape[2] != kFrameSide) {
    format_npy_shape(f.shape, f.rank, shape, sizeof(shape));
    return Status::Error(StatusCode::kDataLoss, "%s: shape %s, expected (n, %d, %d)", frames.name,
                         shape, kFrameSide, kFrameSide);
  }
  if (a.rank != 1) {
    format_npy_shape(a.shape, a.rank, shape, sizeof(shape));
    return Status::Error(StatusCode::kDataLoss, "%s: shape %s, expected (n,)", actions.name, shape);
  }
  if (f.shape[0] != a.shape[0]) {
    return Status::Error(StatusCode::kDataLoss, "%s holds %s frames but %s holds %s actions",
                         frames.name, grouped(f.shape[0]).text, actions.name,
                         grouped(a.shape[0]).text);
  }
  if (f.shape[0] == 0) {
    return Status::Error(StatusCode::kDataLoss, "%s and %s hold 0 pairs; P needs at least 1",
                         frames.name, actions.name);
  }
  if (f.shape[0] > static_cast<uint64_t>(kMaxDemoPairs)) {
    return Status::Error(StatusCode::kOutOfRange, "%s holds %s pairs, more than the %s a run holds",
                         frames.name, grouped(f.shape[0]).text, grouped(kMaxDemoPairs).text);
  }
  RLS_RETURN_IF_ERROR(in_file(frames.name, check_npy_file_size(f, frames.reader.size())));
  RLS_RETURN_IF_ERROR(in_file(actions.name, check_npy_file_size(a, actions.reader.size())));
  *pairs = static_cast<int64_t>(f.shape[0]);
  return Status::Ok();
}

// "<dir>/<name>" into out[kDemoMaxPath]; a path that does not fit is refused, never cut.
Status file_in(const char* dir, const char* name, char* out) {
  const size_t length = std::strlen(dir);
  const bool slash = length > 0 && dir[length - 1] == '/';
  const size_t total = length + (slash ? 0 : 1) + std::strlen(name);
  if (total >= kDemoMaxPath) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "%s: path of %zu chars in a folder of %zu, more than the %zu allowed",
                         name, total, length, kDemoMaxPath - 1);
  }
  std::snprintf(out, kDemoMaxPath, slash ? "%s%s" : "%s/%s", dir, name);
  return Status::Ok();
}

Status open_both(const char* frames_path, const char* actions_path, DemoFile& frames,
                 DemoFile& actions, int64_t* pairs) {
  RLS_RETURN_IF_ERROR(frames.open(frames_path, kDemoFramesFile));
  RLS_RETURN_IF_ERROR(actions.open(actions_path, kDemoActionsFile));
  return check_headers(frames, actions, pairs);
}

Status open_folder(const char* dir, DemoFolder* paths, DemoFile& frames, DemoFile& actions,
                   int64_t* pairs) {
  RLS_RETURN_IF_ERROR(file_in(dir, kDemoFramesFile, paths->frames_path));
  RLS_RETURN_IF_ERROR(file_in(dir, kDemoActionsFile, paths->actions_path));
  return open_both(paths->frames_path, paths->actions_path, frames, actions, pairs);
}

// Actions, checked element by element, into out[0..pairs).
Status read_actions(DemoFile& actions, int64_t pairs, int action_count, int32_t* out) {
  return in_file(actions.name,
                 npy_read_integers(actions.source, actions.header, static_cast<uint64_t>(pairs), 0,
                                   action_count - 1, out));
}

// The same check with nowhere to keep the actions: a piece at a time through a stack buffer,
// each element named by its index in the whole array.
Status check_actions(DemoFile& actions, int64_t pairs, int action_count) {
  int32_t piece[256];
  const uint64_t total = static_cast<uint64_t>(pairs);
  for (uint64_t done = 0; done < total;) {
    const uint64_t count = total - done < 256 ? total - done : 256;
    RLS_RETURN_IF_ERROR(
        in_file(actions.name, npy_read_integers(actions.source, actions.header, count, 0,
                                                action_count - 1, piece, done)));
    done += count;
  }
  return Status::Ok();
}

// A file read again after startup must be the one checked before it.
Status same_crc(const DemoFile& file, uint32_t checked) {
  if (file.source.crc() == checked) return Status::Ok();
  return Status::Error(StatusCode::kDataLoss,
                       "%s changed after it was checked: CRC32 %08x, checked as %08x", file.name,
                       file.source.crc(), checked);
}

// episode_starts.npy's header against the folder's pairs (its dtype the header reader has
// already held to the integers): the count of starts, each a pair's index.
Status check_episodes_header(DemoFile& episodes, int64_t pairs, int64_t* count) {
  const NpyHeader& h = episodes.header;
  char shape[160];
  if (h.rank != 1) {
    format_npy_shape(h.shape, h.rank, shape, sizeof(shape));
    return Status::Error(StatusCode::kDataLoss, "%s: shape %s, expected (e,)", episodes.name,
                         shape);
  }
  if (h.shape[0] == 0) {
    return Status::Error(StatusCode::kDataLoss,
                         "%s holds 0 starts; expected at least 1 (pair 0 starts an episode)",
                         episodes.name);
  }
  // Strictly increasing starts below n are at most n of them; saying so before the size check
  // names a wrong file as such rather than as a truncated one.
  if (h.shape[0] > static_cast<uint64_t>(pairs)) {
    return Status::Error(StatusCode::kDataLoss,
                         "%s holds %s starts for %s pairs; an episode holds at least one pair",
                         episodes.name, grouped(h.shape[0]).text,
                         grouped(static_cast<uint64_t>(pairs)).text);
  }
  RLS_RETURN_IF_ERROR(in_file(episodes.name, check_npy_file_size(h, episodes.reader.size())));
  *count = static_cast<int64_t>(h.shape[0]);
  return Status::Ok();
}

// Every start, a piece at a time through a stack buffer: the first 0, each after the one before
// and below `pairs`. With `flags` (pairs bytes, zeroed), each start's flag is set as it passes,
// so a changed file read after startup never writes outside them.
Status read_starts(DemoFile& episodes, int64_t count, int64_t pairs, uint8_t* flags) {
  int32_t piece[256];
  int64_t previous = -1;
  const uint64_t total = static_cast<uint64_t>(count);
  for (uint64_t done = 0; done < total;) {
    const uint64_t items = total - done < 256 ? total - done : 256;
    RLS_RETURN_IF_ERROR(
        in_file(episodes.name, npy_read_integers(episodes.source, episodes.header, items, INT32_MIN,
                                                 INT32_MAX, piece, done)));
    for (uint64_t i = 0; i < items; ++i) {
      const unsigned long long index = done + i;
      const int64_t start = piece[i];
      if (index == 0 && start != 0) {
        return Status::Error(StatusCode::kDataLoss, "%s: first start is %lld, expected 0",
                             episodes.name, static_cast<long long>(start));
      }
      if (index > 0 && start <= previous) {
        return Status::Error(StatusCode::kDataLoss,
                             "%s: start %llu is %lld, not after start %llu (%lld)", episodes.name,
                             index, static_cast<long long>(start), index - 1,
                             static_cast<long long>(previous));
      }
      if (start >= pairs) {
        return Status::Error(
            StatusCode::kDataLoss, "%s: start %llu is %lld, past the last pair (%lld)",
            episodes.name, index, static_cast<long long>(start), static_cast<long long>(pairs - 1));
      }
      if (flags != nullptr) flags[start] = 1;
      previous = start;
    }
    done += items;
  }
  return Status::Ok();
}

// Little-endian int32s whatever the host (the headers say '<'), gathered a piece at a time.
class I4Writer {
 public:
  explicit I4Writer(AtomicFileWriter& file) : file_(file) {}
  Status add(int32_t value) {
    const uint32_t v = static_cast<uint32_t>(value);
    for (size_t b = 0; b < 4; ++b)
      bytes_[used_ + b] = static_cast<uint8_t>(v >> (8 * b));
    used_ += 4;
    return used_ == sizeof(bytes_) ? flush() : Status::Ok();
  }
  Status flush() {
    const size_t used = used_;
    used_ = 0;
    return used > 0 ? file_.write(bytes_, used) : Status::Ok();
  }

 private:
  AtomicFileWriter& file_;
  uint8_t bytes_[1024];
  size_t used_ = 0;
};

}  // namespace

Crc32Text crc32_text(uint32_t crc) {
  Crc32Text out;
  std::snprintf(out.text, sizeof(out.text), "%08x", crc);
  return out;
}

Status read_demo_pairs(const char* dir, int64_t* pairs) {
  DemoFolder paths;
  DemoFile frames, actions;
  return open_folder(dir, &paths, frames, actions, pairs);
}

Status check_demo_folder(const char* dir, int action_count, DemoFolder* folder) {
  const size_t length = std::strlen(dir);
  if (length >= kDemoMaxPath) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "folder path of %zu chars, more than the %zu allowed", length,
                         kDemoMaxPath - 1);
  }
  DemoFolder result;
  std::memcpy(result.dir, dir, length + 1);
  DemoFile frames, actions;
  RLS_RETURN_IF_ERROR(open_folder(result.dir, &result, frames, actions, &result.pairs));
  char episodes_path[kDemoMaxPath];
  RLS_RETURN_IF_ERROR(file_in(result.dir, kDemoEpisodesFile, episodes_path));
  // Pixels need no check (every byte is a grey level); they are read for the CRC.
  uint8_t chunk[4096];
  for (uint64_t left = frames.header.data_bytes; left > 0;) {
    const size_t bytes = left < sizeof(chunk) ? static_cast<size_t>(left) : sizeof(chunk);
    RLS_RETURN_IF_ERROR(in_file(frames.name, frames.source.read(chunk, bytes)));
    left -= bytes;
  }
  RLS_RETURN_IF_ERROR(check_actions(actions, result.pairs, action_count));
  result.frames_crc32 = frames.source.crc();
  result.actions_crc32 = actions.source.crc();
  // Only a name that is not there at all makes a folder without episodes: anything else under
  // it (a dangling link, a file that cannot be read) is a file that failed to open.
  struct stat info;
  if (::lstat(episodes_path, &info) == 0) {
    DemoFile episodes;
    RLS_RETURN_IF_ERROR(episodes.open(episodes_path, kDemoEpisodesFile));
    RLS_RETURN_IF_ERROR(check_episodes_header(episodes, result.pairs, &result.episodes));
    RLS_RETURN_IF_ERROR(read_starts(episodes, result.episodes, result.pairs, nullptr));
    result.has_episodes = true;
    std::memcpy(result.episodes_path, episodes_path, sizeof(episodes_path));
    result.episodes_crc32 = episodes.source.crc();
  } else if (errno != ENOENT) {
    return Status::Error(StatusCode::kIoError, "%s: file: cannot look up %s: %s", kDemoEpisodesFile,
                         episodes_path, std::strerror(errno));
  }
  *folder = result;
  return Status::Ok();
}

Status load_demo_folder(const DemoFolder& folder, int action_count, uint8_t* frames_out,
                        int32_t* actions_out, int64_t capacity) {
  DemoFile frames, actions;
  int64_t pairs = 0;
  RLS_RETURN_IF_ERROR(open_both(folder.frames_path, folder.actions_path, frames, actions, &pairs));
  if (pairs != folder.pairs || pairs > capacity) {
    return Status::Error(StatusCode::kDataLoss,
                         "%s holds %s pairs now, %s when it was checked (room for %s)", frames.name,
                         grouped(static_cast<uint64_t>(pairs)).text,
                         grouped(static_cast<uint64_t>(folder.pairs)).text,
                         grouped(static_cast<uint64_t>(capacity)).text);
  }
  RLS_RETURN_IF_ERROR(in_file(
      frames.name, frames.source.read(frames_out, static_cast<size_t>(frames.header.data_bytes))));
  RLS_RETURN_IF_ERROR(read_actions(actions, pairs, action_count, actions_out));
  RLS_RETURN_IF_ERROR(same_crc(frames, folder.frames_crc32));
  return same_crc(actions, folder.actions_crc32);
}

Status load_demo_episode_starts(const DemoFolder& folder, uint8_t* starts, int64_t capacity) {
  if (!folder.has_episodes) {
    return Status::Error(StatusCode::kFailedPrecondition,
                         "%s: not in %s: its pairs carry no episode boundaries", kDemoEpisodesFile,
                         folder.dir);
  }
  if (capacity < folder.pairs) {
    return Status::Error(StatusCode::kOutOfRange, "%s: room for %s pairs, the folder holds %s",
                         kDemoEpisodesFile, grouped(static_cast<uint64_t>(capacity)).text,
                         grouped(static_cast<uint64_t>(folder.pairs)).text);
  }
  DemoFile episodes;
  int64_t count = 0;
  RLS_RETURN_IF_ERROR(episodes.open(folder.episodes_path, kDemoEpisodesFile));
  RLS_RETURN_IF_ERROR(check_episodes_header(episodes, folder.pairs, &count));
  if (count != folder.episodes) {
    return Status::Error(StatusCode::kDataLoss, "%s holds %s starts now, %s when it was checked",
                         episodes.name, grouped(static_cast<uint64_t>(count)).text,
                         grouped(static_cast<uint64_t>(folder.episodes)).text);
  }
  std::memset(starts, 0, static_cast<size_t>(folder.pairs));
  RLS_RETURN_IF_ERROR(read_starts(episodes, count, folder.pairs, starts));
  return same_crc(episodes, folder.episodes_crc32);
}

Status write_demo_folder(const char* dir, const uint8_t* frames, const int32_t* actions,
                         int64_t count, const uint8_t* episode_starts) {
  if (count < 1) {
    return Status::Error(StatusCode::kInvalidArgument, "no demonstration pairs to write");
  }
  DemoFolder paths;
  RLS_RETURN_IF_ERROR(file_in(dir, kDemoFramesFile, paths.frames_path));
  RLS_RETURN_IF_ERROR(file_in(dir, kDemoActionsFile, paths.actions_path));
  RLS_RETURN_IF_ERROR(file_in(dir, kDemoEpisodesFile, paths.episodes_path));
  int64_t episodes = 0;
  if (episode_starts != nullptr) {
    if (episode_starts[0] != 1) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "%s: pair 0 has flag %u; the first pair always starts an episode (1)",
                           kDemoEpisodesFile, episode_starts[0]);
    }
    for (int64_t i = 0; i < count; ++i) {
      if (episode_starts[i] > 1) {
        return Status::Error(StatusCode::kInvalidArgument,
                             "%s: pair %lld has flag %u, expected 0 or 1", kDemoEpisodesFile,
                             static_cast<long long>(i), episode_starts[i]);
      }
      episodes += episode_starts[i];
    }
  }
  const char* const targets[3] = {paths.frames_path, paths.actions_path, paths.episodes_path};
  for (const char* path : targets) {
    struct stat info;
    if (::stat(path, &info) == 0) {
      return Status::Error(StatusCode::kFailedPrecondition, "%s exists; not replacing it", path);
    }
  }
  const uint64_t frame_shape[3] = {static_cast<uint64_t>(count), kFrameSide, kFrameSide};
  const uint64_t action_shape[1] = {static_cast<uint64_t>(count)};
  const uint64_t episode_shape[1] = {static_cast<uint64_t>(episodes)};
  AtomicFileWriter frames_file, actions_file, episodes_file;
  RLS_RETURN_IF_ERROR(frames_file.open(paths.frames_path));
  RLS_RETURN_IF_ERROR(write_npy_header(frames_file, "|u1", frame_shape, 3, nullptr));
  RLS_RETURN_IF_ERROR(frames_file.write(frames, static_cast<size_t>(count) * kFrameBytes));
  RLS_RETURN_IF_ERROR(actions_file.open(paths.actions_path));
  RLS_RETURN_IF_ERROR(write_npy_header(actions_file, "<i4", action_shape, 1, nullptr));
  {
    I4Writer out(actions_file);
    for (int64_t i = 0; i < count; ++i)
      RLS_RETURN_IF_ERROR(out.add(actions[i]));
    RLS_RETURN_IF_ERROR(out.flush());
  }
  if (episode_starts != nullptr) {
    RLS_RETURN_IF_ERROR(episodes_file.open(paths.episodes_path));
    RLS_RETURN_IF_ERROR(write_npy_header(episodes_file, "<i4", episode_shape, 1, nullptr));
    I4Writer out(episodes_file);
    for (int64_t i = 0; i < count; ++i) {
      if (episode_starts[i] != 0) RLS_RETURN_IF_ERROR(out.add(static_cast<int32_t>(i)));
    }
    RLS_RETURN_IF_ERROR(out.flush());
  }
  // actions.npy is renamed last: a folder without it is refused by check_demo_folder, and record
  // refuses to write over the files already renamed, so whatever a failure (or a kill) stops
  // between the renames is never read as a set. episode_starts.npy goes first because a set
  // without it is a valid one, with its episodes silently lost. A failure reported here takes
  // back the files this call renamed (nothing was there before).
  if (episode_starts != nullptr) RLS_RETURN_IF_ERROR(episodes_file.commit());
  const Status frames_committed = frames_file.commit();
  const Status actions_committed = frames_committed.ok() ? actions_file.commit() : frames_committed;
  if (!actions_committed.ok()) {
    if (frames_committed.ok()) ::unlink(paths.frames_path);
    if (episode_starts != nullptr) ::unlink(paths.episodes_path);
  }
  return actions_committed;
}

}  // namespace rls
