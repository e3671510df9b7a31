// The one rule for "would this output overwrite an input": the same file in any spelling
// (relative or absolute, "..", symbolic links) or a hard link of it, i.e. the same device and
// inode. An output that does not exist yet cannot be an input.
#pragma once

#include <sys/types.h>

#include <compare>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/errors.h"

namespace radmatch {

// A file's identity: the same for every spelling of its path and for its hard links.
struct FileId {
  dev_t device = 0;
  ino_t inode = 0;
  auto operator<=>(const FileId&) const = default;
};

// An input file must be a regular file: throws InputError "PATH: no such file", "PATH: is a
// folder, not a file" or "PATH: not a regular file (a pipe, device or socket)" — a named pipe
// with no writer would block a read forever, /dev/zero would never end — and, when
// `max_bytes` > 0, "PATH: N bytes, more than the limit of M".
void require_regular_file(const std::string& path, uintmax_t max_bytes = 0);

// The identity of the file at `path` (symbolic links followed), or nothing if it does not exist.
std::optional<FileId> file_id(const std::string& path);

// True when both exist and are the same file.
bool same_file(const std::string& a, const std::string& b);

// Many inputs, stat'ed once, for checking many outputs against them.
class InputFiles {
 public:
  InputFiles() = default;
  explicit InputFiles(const std::vector<std::string>& inputs);
  void add(const std::string& input);
  // The input that `output` is (as given to add), or nullptr.
  const std::string* overwritten_by(const std::string& output) const;

 private:
  std::map<FileId, std::string> inputs_;
};

// Throws InputError("NAME: would overwrite an input") when `output` is one of `inputs`; NAME
// is `name` if given, else the output's path.
void refuse_overwriting_input(const std::string& output, const std::vector<std::string>& inputs,
                              const std::string& name = {});

}  // namespace radmatch
