// Pairs files, like COLMAP's pair lists: two image paths a line, separated by tabs when the
// line has one (so that paths may hold spaces), else by whitespace; blank lines and lines
// starting with # are skipped.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "io/errors.h"

namespace radmatch {

using ImagePathPair = std::pair<std::string, std::string>;

// Throws InputError for a file that cannot be opened or a line without exactly two paths
// ("FILE:LINE: ..."), IoError for a read error.
std::vector<ImagePathPair> read_pairs_file(const std::string& path);

// A pairs file's text: `comment` (without its '#') on the first line, then the pairs of
// `images` (indices into it), tab-separated, one a line.
std::string pairs_file_text(const std::vector<std::string>& images, const std::vector<std::pair<int, int>>& pairs,
                            const std::string& comment);

}  // namespace radmatch
