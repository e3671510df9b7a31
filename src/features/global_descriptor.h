// A global descriptor per image for shortlisting pairs (`radmatch rank --shortlist K`): VLAD
// (Jégou et al. 2010) over the image's SIFT descriptors, with the refinements of Arandjelović &
// Zisserman ("Three things everyone should know", 2012: RootSIFT; "All about VLAD", 2013:
// intra-normalisation) and Jégou et al. 2012 (power normalisation):
//
//   RootSIFT     d ← sqrt(d / |d|₁), a unit vector whose dot products are the Hellinger kernel;
//   vocabulary   k-means (k-means++ starts from a fixed seed, Lloyd iterations) on a sample of
//                the collection's own RootSIFT descriptors;
//   VLAD         for each word, the sum of the residuals d − c of the descriptors nearest to it;
//                each word's block L2-normalised (intra-normalisation: a burst of similar
//                descriptors counts once), then signed square roots, then the whole L2-normalised.
//
// Two images' similarity is the dot product of their VLADs (cosine, in [−1, 1]). Every step is
// deterministic: the same descriptors in the same order give the same vocabulary and the same
// VLADs bit for bit (fixed summation orders, whatever the number of threads).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace radmatch {

constexpr int kSiftDims = 128;

// RootSIFT of each row of `desc` (n × 128, CV_32F); a zero row stays zero.
cv::Mat root_sift(const cv::Mat& desc);

struct VladVocabulary {
  cv::Mat words;  // k × 128, CV_32F, RootSIFT space
  int size() const { return words.rows; }
};

struct VocabularyOptions {
  int words = 64;
  int max_iterations = 25;     // Lloyd iterations (fewer when the assignment stops changing)
  uint64_t seed = 1;           // k-means++ starts
  int threads = 1;             // the assignment step in parallel (the result does not depend on it)
};

// k-means on `samples` (n × 128 RootSIFT rows, n ≥ 1); fewer words than requested when there
// are fewer distinct samples. An empty cluster is restarted at the sample farthest from its word.
VladVocabulary train_vocabulary(const cv::Mat& samples, const VocabularyOptions& options = {});

// The VLAD of one image's RootSIFT descriptors: words × 128 floats, unit norm (all zero when
// there are no descriptors).
std::vector<float> vlad(const cv::Mat& root_descriptors, const VladVocabulary& vocabulary);

// Σ a[i]·b[i] in a fixed order (eight interleaved partial sums): vectorisable and deterministic.
float dot(const float* a, const float* b, int n);

}  // namespace radmatch
