// Tracks: one scene point followed through the views of a sequence, chained from the verified
// matches of neighbouring views (calibrate.h). A match (x_a in view a, x_b in view b) extends
// the track that already holds view a's keypoint (the same corner matched in the pair before:
// same keypoint key), else the track holding a point of view a within the link tolerance of
// x_a (keypoints of another detector), else starts a new one.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace radmatch {

struct TrackObservation {
  int view = 0;
  Eigen::Vector2d x = Eigen::Vector2d::Zero();  // pixels of the original image
};

struct Track {
  std::vector<TrackObservation> observations;  // by increasing view
};

class TrackBuilder {
 public:
  explicit TrackBuilder(double link_tolerance_px = 1.0) : tolerance_(link_tolerance_px) {}

  // The verified matches of views a < b (x_a[i] ↔ x_b[i], pixels; key_a[i], key_b[i] name the
  // keypoints within their views, e.g. the detector and the keypoint's index). A match whose
  // view-b point would give its track a second, different point in b is left out (and counted).
  void add_matches(int view_a, int view_b, const std::vector<Eigen::Vector2d>& x_a,
                   const std::vector<Eigen::Vector2d>& x_b, const std::vector<int64_t>& key_a,
                   const std::vector<int64_t>& key_b);
  // Drops the lookup of views before `view` (no later match will name them): memory stays
  // bounded by the views still linked, not by the length of the sequence.
  void forget_views_before(int view);

  // Tracks seen in at least min_views views.
  std::vector<Track> tracks(int min_views) const;
  int conflicts() const { return conflicts_; }

 private:
  using Cells = std::unordered_map<int64_t, std::vector<int>>;  // grid cell → track ids
  int find(int view, const Eigen::Vector2d& x) const;  // a track with a point of `view` near x, or −1
  int find_key(int view, int64_t key) const;            // the track holding the keypoint, or −1
  void index(int view, const Eigen::Vector2d& x, int64_t key, int track);
  int64_t cell_key(int cx, int cy) const;

  double tolerance_;
  std::vector<Track> tracks_;
  std::unordered_map<int, Cells> cells_;  // per view
  std::unordered_map<int, std::unordered_map<int64_t, int>> keys_;  // per view: keypoint key → track
  int conflicts_ = 0;
};

}  // namespace radmatch
