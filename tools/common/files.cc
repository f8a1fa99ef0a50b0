#include "tools/common/files.h"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <sstream>

#include "runtime/host/posix_file.h"

namespace rls::tools {

bool path_exists(const std::string& path) {
  struct stat info;
  return ::stat(path.c_str(), &info) == 0;
}

bool file_exists(const std::string& path) {
  struct stat info;
  return ::stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

std::string absolute_path(const std::string& path) {
  std::string full = path;
  if (full.empty() || full[0] != '/') {
    char cwd[4096];
    full =
        (::getcwd(cwd, sizeof(cwd)) != nullptr ? std::string(cwd) : std::string(".")) + "/" + full;
  }
  std::vector<std::string> parts;
  std::istringstream in(full);
  std::string part;
  while (std::getline(in, part, '/')) {
    if (part.empty() || part == ".") continue;
    if (part == "..") {
      if (!parts.empty()) parts.pop_back();
      continue;
    }
    parts.push_back(part);
  }
  std::string out;
  for (const std::string& p : parts)
    out += "/" + p;
  return out.empty() ? "/" : out;
}

bool make_directories(const std::string& path, std::string* error) {
  const std::string full = absolute_path(path);
  size_t at = 0;
  while (at != std::string::npos) {
    at = full.find('/', at + 1);
    const std::string prefix = full.substr(0, at);
    if (prefix.empty() || path_exists(prefix)) continue;
    if (::mkdir(prefix.c_str(), 0755) != 0 && errno != EEXIST) {
      *error = prefix + ": " + std::strerror(errno);
      return false;
    }
  }
  struct stat info;
  if (::stat(full.c_str(), &info) != 0 || !S_ISDIR(info.st_mode)) {
    *error = full + ": not a directory";
    return false;
  }
  return true;
}

std::vector<std::string> directory_entries(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* entry = ::readdir(d)) {
      const std::string name = entry->d_name;
      if (name != "." && name != "..") names.push_back(name);
    }
    ::closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

bool read_whole_file(const std::string& path, std::vector<uint8_t>* bytes, std::string* error) {
  // Through the runtime's FileReader, not a stream: its reads pass the file layer's fault hook
  // like every other read and write of the tools.
  FileReader reader;
  if (!reader.open(path.c_str()).ok()) {
    // A directory or device opens as a stream but cannot be read: the message it always had.
    *error = path + (path_exists(path) && !file_exists(path) ? ": read error" : ": cannot open");
    return false;
  }
  bytes->resize(reader.size());
  if (!reader.read(bytes->data(), bytes->size()).ok()) {
    *error = path + ": read error";
    return false;
  }
  return true;
}

Status write_file_atomically(const std::string& path, const void* data, size_t size) {
  AtomicFileWriter writer;
  RLS_RETURN_IF_ERROR(writer.open(path.c_str()));
  RLS_RETURN_IF_ERROR(writer.write(data, size));
  return writer.commit();
}

Status write_file_atomically(const std::string& path, const std::vector<uint8_t>& bytes) {
  return write_file_atomically(path, bytes.data(), bytes.size());
}

Status write_text_atomically(const std::string& path, const std::string& text) {
  return write_file_atomically(path, text.data(), text.size());
}

std::string json_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace rls::tools
