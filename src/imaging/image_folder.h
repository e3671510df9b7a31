// The one folder walk for images: a folder's image files by their names (image_file.h), hidden
// names skipped, sorted by name, subfolders on request (depth first, in the same order; not
// through symbolic links to folders).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace radmatch::imaging {

struct FolderWalkOptions {
  bool recursive = false;
  // With `recursive`: subfolders to leave out (e.g. the output folder).
  std::function<bool(const std::filesystem::path& folder)> skip_folder;
};

struct FolderListingError {
  std::string folder, message;  // message: the system's reason
};

struct FolderListing {
  std::vector<std::filesystem::path> images;  // FOLDER/NAME, as spelled from the folder given
  int ignored = 0;                            // regular files that are not images by their names
  std::vector<FolderListingError> errors;     // folders that could not be (fully) read
};

FolderListing list_image_folder(const std::filesystem::path& folder, const FolderWalkOptions& options = {});

// Images and folders → image paths: a file as given, a folder's images (not recursive) in
// their sorted order. Throws IoError ("FOLDER: cannot list the folder: ...") for a folder
// that cannot be read.
std::vector<std::string> expand_image_inputs(const std::vector<std::string>& inputs);

}  // namespace radmatch::imaging
