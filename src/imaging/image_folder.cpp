#include "imaging/image_folder.h"

#include <algorithm>

#include "imaging/image_file.h"
#include "io/errors.h"

namespace fs = std::filesystem;

namespace radmatch::imaging {
namespace {

bool hidden(const fs::path& p) {
  const std::string name = p.filename().string();
  return !name.empty() && name[0] == '.';
}

void walk(const fs::path& dir, const FolderWalkOptions& options, FolderListing& out) {
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) {
    out.errors.push_back({dir.string(), ec.message()});
    return;
  }
  std::vector<fs::directory_entry> entries;
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) {
      out.errors.push_back({dir.string(), ec.message()});
      break;
    }
    entries.push_back(*it);
  }
  std::sort(entries.begin(), entries.end(),
            [](const fs::directory_entry& a, const fs::directory_entry& b) { return a.path() < b.path(); });
  for (const auto& e : entries) {
    if (hidden(e.path())) continue;
    std::error_code sec;
    if (e.is_directory(sec)) {
      // Symbolic links to folders are not followed (no loops).
      if (options.recursive && !e.is_symlink(sec) && !(options.skip_folder && options.skip_folder(e.path())))
        walk(e.path(), options, out);
    } else if (e.is_regular_file(sec)) {
      if (image_format_for(e.path()))
        out.images.push_back(e.path());
      else
        ++out.ignored;
    }
  }
}

}  // namespace

FolderListing list_image_folder(const fs::path& folder, const FolderWalkOptions& options) {
  FolderListing out;
  walk(folder, options, out);
  return out;
}

std::vector<std::string> expand_image_inputs(const std::vector<std::string>& inputs) {
  std::vector<std::string> out;
  for (const auto& in : inputs) {
    std::error_code ec;
    if (!fs::is_directory(in, ec)) {
      out.push_back(in);
      continue;
    }
    const FolderListing listing = list_image_folder(in);
    if (!listing.errors.empty()) throw IoError(in + ": cannot list the folder: " + listing.errors.front().message);
    for (const auto& p : listing.images) out.push_back(p.string());
  }
  return out;
}

}  // namespace radmatch::imaging
