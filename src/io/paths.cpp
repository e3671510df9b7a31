#include "io/paths.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

namespace radmatch {

std::optional<FileId> file_id(const std::string& path) {
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileId{st.st_dev, st.st_ino};
}

void require_regular_file(const std::string& path, uintmax_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) throw InputError(path + ": no such file");
    throw InputError(path + ": cannot read: " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a folder, not a file");
  if (!S_ISREG(st.st_mode)) throw InputError(path + ": not a regular file (a pipe, device or socket)");
  if (max_bytes > 0 && static_cast<uintmax_t>(st.st_size) > max_bytes)
    throw InputError(path + ": " + std::to_string(st.st_size) + " bytes, more than the limit of " +
                     std::to_string(max_bytes));
}

bool same_file(const std::string& a, const std::string& b) {
  const auto ia = file_id(a);
  return ia && ia == file_id(b);
}

InputFiles::InputFiles(const std::vector<std::string>& inputs) {
  for (const auto& in : inputs) add(in);
}

void InputFiles::add(const std::string& input) {
  if (const auto id = file_id(input)) inputs_.emplace(*id, input);
}

const std::string* InputFiles::overwritten_by(const std::string& output) const {
  const auto id = file_id(output);
  if (!id) return nullptr;
  const auto it = inputs_.find(*id);
  return it == inputs_.end() ? nullptr : &it->second;
}

void refuse_overwriting_input(const std::string& output, const std::vector<std::string>& inputs,
                              const std::string& name) {
  if (output.empty()) return;
  if (InputFiles(inputs).overwritten_by(output))
    throw InputError((name.empty() ? output : name) + ": would overwrite an input");
}

}  // namespace radmatch
