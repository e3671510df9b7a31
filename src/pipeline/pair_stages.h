// The stages of match_pair (pair_pipeline.h), one file each (docs/architecture.md): one
// matcher's attempt, the front end (pair_attempt.cpp: features of both images, putative matches,
// the consensus filter, the estimate), guided re-matching after a SIFT model
// (guided_rematch.cpp), the per-image features (image_features.cpp); match_pair itself
// (pair_pipeline.cpp) chooses and falls back. Internal to pipeline/.
#pragma once

#include <chrono>
#include <exception>
#include <optional>
#include <thread>

#include "pipeline/pair_pipeline.h"

namespace radmatch {

using PairClock = std::chrono::steady_clock;
inline double ms_since(PairClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(PairClock::now() - t0).count();
}

// Both images' features in parallel (a no-op for those already computed); the milliseconds.
template <class Prepare>
double prepare_both(const ImageFeatures& fa, const ImageFeatures& fb, Prepare&& prepare) {
  const auto t0 = PairClock::now();
  std::exception_ptr failure;
  std::thread other([&] {
    try {
      prepare(fb);
    } catch (...) {
      failure = std::current_exception();
    }
  });
  try {
    prepare(fa);
  } catch (...) {
    other.join();
    throw;
  }
  other.join();
  if (failure) std::rethrow_exception(failure);
  return ms_since(t0);
}

// The robust estimation on an attempt's putative matches (replacing any earlier estimate).
void estimate_attempt(PairAttempt* at, const LoadedImage& a, const LoadedImage& b, const EstimateOptions& eo);

// The coarse-to-fine search's motion (PairOptions::coarse_to_fine), when it applies.
std::optional<CoarseMotion> coarse_motion_of(const ImageFeatures& fa, const ImageFeatures& fb, const PairOptions& o);

// One matcher's attempt: keypoints, putative matches (NCC centred by the coarse motion when
// given), the consensus filter, the estimate with `eo`.
PairAttempt run_attempt(MatcherKind kind, const ImageFeatures& fa, const ImageFeatures& fb, const PairOptions& o,
                        const EstimateOptions& eo, const std::optional<CoarseMotion>& coarse = std::nullopt);

// PairOptions::guided, on an attempt with a model.
void guided_rematch(PairAttempt* at, const ImageFeatures& fa, const ImageFeatures& fb, const PairOptions& o,
                    const EstimateOptions& eo);

}  // namespace radmatch
