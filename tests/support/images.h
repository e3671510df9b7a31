// Helpers for tests that run `radmatch undistort/distort` on real files: writing test images,
// the expected output computed in-process, and scanning output folders.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "data-synth/synth.h"
#include "imaging/remap_table.h"

namespace radmatch::testing {

// Writes `image` to `path` (format by extension); fails the test if that is impossible.
void write_image(const std::string& path, const cv::Mat& image);

// What undistort (or distort) with --lambda, default centre, and the given fit/interp makes of
// `image` (before encoding).
cv::Mat expected_warp(const cv::Mat& image, double lambda, imaging::WarpDirection direction,
                      imaging::FitMode fit = imaging::FitMode::Same,
                      imaging::Interpolation interp = imaging::Interpolation::Linear);  // the CLI default

// The two photos of a rendered synthetic scene (400x300, λ1 −0.2, λ2 −0.4, 2x supersampling),
// as used by the rank tests, written to path1 and path2.
void render_scene_pair(synth::SceneType type, uint64_t seed, const std::string& path1, const std::string& path2);

// A 320x240 colour image of blurred uniform noise (texture for matchers and codecs; the
// global cv::theRNG drives it), written as JPEG (quality 90) to `jpeg_path` and as PNG to
// `png_path` when they are not empty. Returns the image.
cv::Mat write_noise_image(const std::string& jpeg_path, const std::string& png_path, double blur_sigma);

// Writes `frames` (8-bit BGR, one size) as a Motion-JPEG AVI (OpenCV's own writer, no FFmpeg
// needed) at `fps`; fails the test if that is impossible.
void write_mjpeg_video(const std::string& path, const std::vector<cv::Mat>& frames, double fps);

// Every regular file under `dir` (recursively), as paths relative to it, sorted.
std::vector<std::string> files_under(const std::string& dir);

// Whether any file under `dir` is a temporary output (".NAME.radmatch-tmp-…").
bool has_temp_files(const std::string& dir);

}  // namespace radmatch::testing
