#include "io/matches_file.h"

#include "io/paths.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "io/errors.h"

namespace radmatch {

MatchesFile read_matches_file(const std::string& path) {
  require_regular_file(path);
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  MatchesFile m;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    std::string field;
    double v[4];
    int k = 0;
    while (k < 4 && fields >> field) {
      char* end = nullptr;
      v[k] = std::strtod(field.c_str(), &end);
      if (end == field.c_str() || *end != '\0')
        throw InputError(path + ":" + std::to_string(number) + ": not a number: '" + field + "'");
      if (!std::isfinite(v[k]))
        throw InputError(path + ":" + std::to_string(number) + ": not a finite number: '" + field + "'");
      ++k;
    }
    if (k == 0) continue;
    if (k < 4)
      throw InputError(path + ":" + std::to_string(number) + ": expected four numbers x1 y1 x2 y2, found " +
                       std::to_string(k));
    m.x1.emplace_back(v[0], v[1]);
    m.x2.emplace_back(v[2], v[3]);
    m.line_numbers.push_back(number);
  }
  if (in.bad()) throw IoError(path + ": read error");
  return m;
}

void check_matches_inside(const MatchesFile& m, const std::string& path, int w1, int h1, int w2, int h2) {
  auto inside = [](const Eigen::Vector2d& p, int w, int h) {
    return p.x() >= -0.5 && p.y() >= -0.5 && p.x() <= w - 0.5 && p.y() <= h - 0.5;
  };
  for (int i = 0; i < m.size(); ++i) {
    const bool first = inside(m.x1[i], w1, h1);
    if (first && inside(m.x2[i], w2, h2)) continue;
    const Eigen::Vector2d& p = first ? m.x2[i] : m.x1[i];
    const int w = first ? w2 : w1, h = first ? h2 : h1;
    std::ostringstream msg;
    msg << path << ":" << m.line_numbers[i] << ": point (" << p.x() << ", " << p.y() << ") is outside image "
        << (first ? 2 : 1) << " (" << w << "x" << h << ")";
    throw InputError(msg.str());
  }
}

}  // namespace radmatch
