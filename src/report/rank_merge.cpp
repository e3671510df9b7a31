#include "report/rank_merge.h"

#include <algorithm>
#include <map>

#include "imaging/image_file.h"
#include "io/errors.h"
#include "report/report.h"

namespace radmatch {

MergedRanking merge_rank_reports(const std::vector<std::string>& files, int top) {
  std::vector<RankRow> rows;
  std::vector<std::string> sources;
  std::vector<nlohmann::json> reports;
  for (const std::string& f : files) {
    nlohmann::json a;
    const std::vector<unsigned char> bytes = imaging::read_file_bytes(f);
    try {
      a = nlohmann::json::parse(bytes.begin(), bytes.end());
    } catch (const nlohmann::json::exception& e) {
      throw InputError(f + ": not JSON (" + e.what() + ")");
    }
    if (!a.is_array()) throw InputError(f + ": not a rank --json report (an array)");
    for (const auto& report : a) {
      rows.push_back(rank_row_from_json(report, f));
      sources.push_back(f);
      reports.push_back(report);
    }
  }
  MergedRanking m;
  m.rows = merge_rankings(rows, sources);
  // Reports follow their rows into the merged order (positions are unique once merged).
  std::map<int, const nlohmann::json*> by_position;
  for (size_t i = 0; i < rows.size(); ++i) by_position[rows[i].position] = &reports[i];
  m.any_scored = std::any_of(m.rows.begin(), m.rows.end(), [](const RankRow& r) { return r.scored; });
  if (top > 0 && static_cast<int>(m.rows.size()) > top) m.rows.resize(top);
  for (const RankRow& r : m.rows) m.reports.push_back(*by_position.at(r.position));
  return m;
}

}  // namespace radmatch
