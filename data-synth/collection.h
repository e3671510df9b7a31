// A rendered collection with known overlaps, for measuring shortlists (`radmatch synth
// --collection N`): many views of one or several rooms, each view's share of the other views
// computed from the geometry.
//
// Each scene is a closed room (six textured walls, x ±2.2, y ±1.6, z from −2 to 6.5) with six
// boxes, three in front of the walking area and three behind it, textures and layout from the
// scene's seed (scene_surfaces' general room, plus a front wall and the boxes mirrored). Its
// views walk once around a loop through the room's middle (an ellipse of half axes 1.2 and 0.45
// in x and z, rising and falling by 0.3 in y), each turned by the loop's angle, so that the
// camera looks once in every direction, with random jitter of position (σ 0.05), heading
// (σ 6°), pitch (±8° wave, σ 4°) and roll (σ 3°). All views share one camera: size, horizontal
// field of view and division-model λ.
//
// Overlap: view a's share of view b is the share of a grid of a's pixels (about `grid` along
// the longer side) whose surface point b sees, inside its image and unoccluded. The pair's
// overlap is the smaller of its two shares. Views of different scenes share nothing.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "data-synth/render.h"

namespace radmatch::synth {

struct CollectionParams {
  int views = 200;
  int scenes = 0;             // 0: one scene per 50 views (rounded up)
  int width = 320, height = 240;
  double lambda = -0.2;       // every view's, normalised units
  double hfov_deg = 65.0;     // of the pinhole camera before distortion
  uint64_t seed = 1;
  int grid = 40;              // overlap samples along the longer image side
};

struct CollectionView {
  std::string name;           // the image's file stem, s<scene>_v<index>
  int scene = 0, index = 0;   // index: along the scene's loop
  View view;
};

struct ViewOverlap {
  int a = 0, b = 0;           // views, a < b
  double ab = 0.0, ba = 0.0;  // a's share seen by b, b's share seen by a
  double overlap() const { return ab < ba ? ab : ba; }
};

struct Collection {
  CollectionParams params;
  double focal_px = 0.0;
  std::vector<std::vector<Surface>> scenes;
  std::vector<CollectionView> views;  // scene by scene, along each loop
};

// Throws std::invalid_argument for parameters that make no collection.
Collection make_collection(const CollectionParams& params);

// Every pair of views of one scene with a share above zero, sorted by (a, b).
std::vector<ViewOverlap> collection_overlaps(const Collection& collection);

// Renders every view to DIR/<name>.EXT (in parallel over pixels) and writes DIR/truth.json
// (the camera, the views' poses, the pairs' overlaps); files through temporary names.
void write_collection(const std::string& dir, const Collection& collection, const RenderOptions& options,
                      const std::string& ext = "png", int jpeg_quality = 92);

}  // namespace radmatch::synth
