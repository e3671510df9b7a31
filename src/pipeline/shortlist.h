// Shortlisting (`radmatch rank IMAGES... --shortlist K`): instead of every pair, each image's K
// most similar images. Similar by the cosine of global descriptors (features/global_descriptor.h:
// VLAD over RootSIFT with a vocabulary of k-means words trained on a sample of the collection's
// own SIFT descriptors, then α-weighted query expansion); the pairs are the symmetric union of every image's top K (a pair is kept
// when either image has the other among its K), each once, ordered by the images' positions in
// the input. Deterministic: the same images in the same order give the same list, whatever the
// number of threads, so every shard of a ranking (--shard) computes the same shortlist.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/feature_store.h"
#include "pipeline/rank_pipeline.h"

namespace radmatch {

struct ShortlistOptions {
  int k = 10;                 // neighbours per image (≥ 1)
  int words = 64;             // the VLAD vocabulary's size
  int max_samples = 30000;    // descriptors the vocabulary is trained on, at most (about)
  int min_samples_per_image = 16;
  int expansion = 3;          // query expansion: each VLAD with its this many most similar (0: none)
  int jobs = 0;               // threads (0: the number of cores)
  std::function<void(const std::string& error)> on_failure;  // an image left out, and why
};

struct Shortlist {
  std::vector<std::pair<int, int>> pairs;  // (i, j), i < j, indices into the images, sorted
  std::vector<double> similarity;          // each pair's cosine of the two VLADs
  std::vector<int> left_out;               // images without a descriptor (unreadable, no SIFT features)
  std::vector<double> matrix;              // n × n cosines, row-major (NaN for the left-out images)
  int words = 0;                           // the vocabulary's size (fewer than asked for few descriptors)
  int samples = 0;                         // descriptors it was trained on
  double ms = 0.0;                         // vocabulary, VLADs and similarities (wall), not the SIFT features
};

// The top-K symmetric union for a similarity matrix (row-major n × n; `valid[i]` false: image i
// takes part in no pair): each valid image's K most similar other valid images (ties to the
// lower index), the pairs as (min, max), each once, sorted.
std::vector<std::pair<int, int>> top_k_union(const std::vector<double>& similarity, const std::vector<bool>& valid,
                                             int k);

// The shortlist of `images` (distinct paths), their SIFT features from `store` (detected, or read
// from its disk cache). Throws std::invalid_argument for k < 1.
Shortlist make_shortlist(const std::vector<std::string>& images, FeatureStore& store, const ShortlistOptions& options);

// The ranking's pair list: the shortlist's pairs, and with window > 0 also the pairs at most
// `window` apart in the order of `images` (the union, sorted; a window pair that is not
// shortlisted has its similarity too).
RankInput shortlisted_input(const std::vector<std::string>& images, const Shortlist& shortlist, int window);

}  // namespace radmatch
