#include "io/matches_file.h"

#include "io/input_file.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "io/errors.h"

namespace radmatch {

MatchesFile read_matches_file(const std::string& path, int score_column) {
  if (score_column != 0 && score_column < 5)
    throw InputError("score column " + std::to_string(score_column) +
                     ": must be 5 or more (columns 1 to 4 are x1 y1 x2 y2)");
  const std::unique_ptr<std::istream> stream = open_text_input(path);
  std::istream& in = *stream;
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
    if (score_column > 0) {
      const std::string where = path + ":" + std::to_string(number) + ": ";
      int column = 4;
      while (column < score_column && fields >> field) ++column;
      if (column < score_column)
        throw InputError(where + "no score in column " + std::to_string(score_column) + " (the row has " +
                         std::to_string(column) + " columns)");
      char* end = nullptr;
      const double score = std::strtod(field.c_str(), &end);
      if (end == field.c_str() || *end != '\0' || !std::isfinite(score))
        throw InputError(where + "score in column " + std::to_string(score_column) + " is not a finite number: '" +
                         field + "'");
      m.scores.push_back(score);
    }
    m.x1.emplace_back(v[0], v[1]);
    m.x2.emplace_back(v[2], v[3]);
    m.line_numbers.push_back(number);
  }
  if (in.bad()) throw IoError(path + ": read error");
  return m;
}

BorderScreen screen_matches_to_images(MatchesFile& m, const std::string& path, int w1, int h1, int w2, int h2,
                                      bool strict, double border_px) {
  auto inside = [](const Eigen::Vector2d& p, int w, int h, double margin) {
    return p.x() >= -0.5 - margin && p.y() >= -0.5 - margin && p.x() <= w - 0.5 + margin && p.y() <= h - 0.5 + margin;
  };
  BorderScreen s;
  MatchesFile kept;
  for (int i = 0; i < m.size(); ++i) {
    const bool in1 = inside(m.x1[i], w1, h1, 0.0), in2 = inside(m.x2[i], w2, h2, 0.0);
    if (!in1 || !in2) {
      const int image = in1 ? 2 : 1;
      const Eigen::Vector2d& p = in1 ? m.x2[i] : m.x1[i];
      const int w = in1 ? w2 : w1, h = in1 ? h2 : h1;
      if (strict) {
        std::ostringstream msg;
        msg << path << ":" << m.line_numbers[i] << ": point (" << p.x() << ", " << p.y() << ") is outside image "
            << image << " (" << w << "x" << h << ")";
        throw InputError(msg.str());
      }
      if (!inside(m.x1[i], w1, h1, border_px) || !inside(m.x2[i], w2, h2, border_px)) {
        if (s.dropped++ == 0) {
          const bool far1 = !inside(m.x1[i], w1, h1, border_px);
          s.first_line = m.line_numbers[i];
          s.first_image = far1 ? 1 : 2;
          s.first_point = far1 ? m.x1[i] : m.x2[i];
        }
        s.dropped_lines.push_back(m.line_numbers[i]);
        continue;
      }
      ++s.kept_near_border;
    }
    kept.x1.push_back(m.x1[i]);
    kept.x2.push_back(m.x2[i]);
    kept.line_numbers.push_back(m.line_numbers[i]);
    if (!m.scores.empty()) kept.scores.push_back(m.scores[i]);
  }
  m = std::move(kept);
  return s;
}

}  // namespace radmatch
