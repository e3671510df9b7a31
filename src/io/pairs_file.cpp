#include "io/pairs_file.h"

#include "io/input_file.h"
#include "io/paths.h"

#include <fstream>
#include <sstream>

namespace radmatch {
namespace {

std::vector<std::string> fields_of(const std::string& line) {
  std::vector<std::string> parts;
  std::stringstream ss(line);
  std::string p;
  if (line.find('\t') != std::string::npos) {
    while (std::getline(ss, p, '\t'))
      if (!p.empty()) parts.push_back(p);
  } else {
    while (ss >> p) parts.push_back(p);
  }
  return parts;
}

}  // namespace

std::vector<ImagePathPair> read_pairs_file(const std::string& path) {
  const std::unique_ptr<std::istream> stream = open_text_input(path);
  std::istream& f = *stream;
  std::vector<ImagePathPair> pairs;
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::vector<std::string> parts = fields_of(line);
    if (parts.size() != 2)
      throw InputError(path + ":" + std::to_string(n) + ": expected two image paths, got " + std::to_string(parts.size()) +
                       " fields");
    pairs.emplace_back(parts[0], parts[1]);
  }
  if (f.bad()) throw IoError(path + ": read error");
  return pairs;
}

std::string pairs_file_text(const std::vector<std::string>& images, const std::vector<std::pair<int, int>>& pairs,
                            const std::string& comment) {
  std::string text = "#" + comment + "\n";
  for (const auto& [i, j] : pairs) text += images[i] + "\t" + images[j] + "\n";
  return text;
}

}  // namespace radmatch
