#include "io/paths.h"

#include <sys/stat.h>

namespace radmatch {

std::optional<FileId> file_id(const std::string& path) {
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileId{st.st_dev, st.st_ino};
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

void refuse_overwriting_inputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs) {
  const InputFiles files(inputs);
  for (const auto& out : outputs)
    if (!out.empty() && files.overwritten_by(out)) throw InputError(out + ": would overwrite an input");
}

}  // namespace radmatch
