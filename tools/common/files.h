// File-system helpers the tools share: what is at a path, absolute paths, mkdir -p, a directory's
// names, whole files read, and whole files written so that a reader never sees half of one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "runtime/status.h"

namespace rls::tools {

// Anything at `path` (a file, a directory, ...), following symlinks.
bool path_exists(const std::string& path);
// A regular file at `path`, following symlinks.
bool file_exists(const std::string& path);
// `path` made absolute against the working directory (no symlinks resolved), "." and ".."
// components and doubled slashes removed.
std::string absolute_path(const std::string& path);
// mkdir -p; false with the reason in *error.
bool make_directories(const std::string& path, std::string* error);
// The names in `dir` but "." and "..", sorted; empty if it cannot be read.
std::vector<std::string> directory_entries(const std::string& dir);

// The whole file; false with "PATH: cannot open" or "PATH: read error" in *error.
bool read_whole_file(const std::string& path, std::vector<uint8_t>* bytes, std::string* error);

// Writes the bytes to path + ".tmp", then renames it over path (the runtime's AtomicFileWriter),
// so a reader never sees a half written file and an old file stays intact if the write fails.
// kIoError names the path and the system's reason.
Status write_file_atomically(const std::string& path, const void* data, size_t size);
Status write_file_atomically(const std::string& path, const std::vector<uint8_t>& bytes);
Status write_text_atomically(const std::string& path, const std::string& text);

// `text` inside a JSON string: quotes and backslashes escaped (paths and commands need no more).
std::string json_escape(const std::string& text);

}  // namespace rls::tools
