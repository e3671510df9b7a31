// A data-synth scene as the input of estimate_two_view: its two cameras' sizes, centres and
// scales, and its correspondences in pixels (shared by the benchmarks that estimate on
// generated scenes).
#pragma once

#include "data-synth/synth.h"
#include "pipeline/estimate_pipeline.h"

namespace radmatch {

inline EstimateInput estimate_input_of(const synth::Scene& scene) {
  EstimateInput in;
  for (const DivisionCamera* c : {&scene.truth.cam1, &scene.truth.cam2}) {
    ImageInfo im;
    im.width = c->width;
    im.height = c->height;
    im.center = c->center;
    im.scale = c->scale;
    (c == &scene.truth.cam1 ? in.image1 : in.image2) = im;
  }
  for (const auto& m : scene.matches) {
    in.x1.push_back(m.x1);
    in.x2.push_back(m.x2);
  }
  return in;
}

}  // namespace radmatch
