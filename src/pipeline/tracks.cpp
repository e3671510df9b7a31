#include "pipeline/tracks.h"

#include <cmath>
#include <limits>

namespace radmatch {

int64_t TrackBuilder::cell_key(int cx, int cy) const {
  return (static_cast<int64_t>(cx) << 32) ^ static_cast<int64_t>(static_cast<uint32_t>(cy));
}

void TrackBuilder::index(int view, const Eigen::Vector2d& x, int64_t key, int track) {
  keys_[view][key] = track;
  const int cx = static_cast<int>(std::floor(x.x() / tolerance_));
  const int cy = static_cast<int>(std::floor(x.y() / tolerance_));
  cells_[view][cell_key(cx, cy)].push_back(track);
}

int TrackBuilder::find_key(int view, int64_t key) const {
  const auto it = keys_.find(view);
  if (it == keys_.end()) return -1;
  const auto k = it->second.find(key);
  return k == it->second.end() ? -1 : k->second;
}

int TrackBuilder::find(int view, const Eigen::Vector2d& x) const {
  const auto it = cells_.find(view);
  if (it == cells_.end()) return -1;
  const int cx = static_cast<int>(std::floor(x.x() / tolerance_));
  const int cy = static_cast<int>(std::floor(x.y() / tolerance_));
  int best = -1;
  double best_d = tolerance_;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy) {
      const auto c = it->second.find(cell_key(cx + dx, cy + dy));
      if (c == it->second.end()) continue;
      for (int t : c->second)
        for (const auto& o : tracks_[t].observations)
          if (o.view == view) {
            const double d = (o.x - x).norm();
            if (d <= best_d) best_d = d, best = t;
          }
    }
  return best;
}

void TrackBuilder::add_matches(int view_a, int view_b, const std::vector<Eigen::Vector2d>& x_a,
                               const std::vector<Eigen::Vector2d>& x_b, const std::vector<int64_t>& key_a,
                               const std::vector<int64_t>& key_b) {
  for (size_t i = 0; i < x_a.size() && i < x_b.size(); ++i) {
    int t = find_key(view_a, key_a[i]);
    if (t < 0) t = find(view_a, x_a[i]);
    if (t < 0) {
      t = static_cast<int>(tracks_.size());
      tracks_.push_back({{{view_a, x_a[i]}}});
      index(view_a, x_a[i], key_a[i], t);
    }
    auto& obs = tracks_[t].observations;
    bool in_b = false;
    for (const auto& o : obs) in_b = in_b || o.view == view_b;
    if (in_b) {
      // A track that already reached view b (a skip link, or two corners of a merged to one).
      bool same = false;
      for (const auto& o : obs) same = same || (o.view == view_b && (o.x - x_b[i]).norm() <= tolerance_);
      if (!same) ++conflicts_;
      continue;
    }
    // Another track may hold this keypoint of view b already (two corners of a chained into one).
    if (find_key(view_b, key_b[i]) >= 0) {
      ++conflicts_;
      continue;
    }
    obs.push_back({view_b, x_b[i]});
    index(view_b, x_b[i], key_b[i], t);
  }
}

void TrackBuilder::forget_views_before(int view) {
  for (auto it = cells_.begin(); it != cells_.end();) it = it->first < view ? cells_.erase(it) : std::next(it);
  for (auto it = keys_.begin(); it != keys_.end();) it = it->first < view ? keys_.erase(it) : std::next(it);
}

std::vector<Track> TrackBuilder::tracks(int min_views) const {
  std::vector<Track> out;
  for (const auto& t : tracks_)
    if (static_cast<int>(t.observations.size()) >= min_views) out.push_back(t);
  return out;
}

}  // namespace radmatch
