// Rendered 8-bit camera images of a Scene (scene.h), computed on demand for the pixels asked for.
//
// Image model, per camera and pixel (i, j) (OpenCV's pixel convention, see scene.h):
//   L(i, j)  = area average of the scene radiance over the pixel: Scene::background, or the
//              radiance of the nearest disk whose silhouette covers the point; the pixel is cut
//              into S^2 horizontal strips (S = supersample) and the covered length of each
//              strip's centre line is exact, so straight edges are rendered exactly except
//              near-horizontal ones, which are located to 1 / S^2 px;
//   B        = L convolved with a normalised Gaussian of blur_sigma_px (optics), truncated at
//              ceil(3 sigma) pixels; the scene is rendered beyond the image border as far as the
//              kernel reaches, so border pixels see the scene, not a padding rule;
//   DN(i, j) = round(255 gain B + brightness + noise_sigma_dn z(i, j)), clamped to 0..255.
// A disk's silhouette is exact for the pinhole model with distortion: the convex hull of its 8
// vertices in undistorted normalised coordinates (exact for a convex box under central
// projection), mapped through the distortion with each hull edge subdivided until the chord is
// within 0.001 px of the curve. Disks with a vertex not in front of the camera, or beyond the
// radius where the distortion polynomial stops growing (it folds back: r > 2.6 for k1 = -0.05),
// are not drawn.
//
// Noise: z(i, j) is a deterministic function of (noise_seed, j * width + i): splitmix64 of the
// pair, whose 8 bytes are summed and standardised (Irwin-Hall of 8 discrete uniforms: mean 0,
// variance 1, within +-4.9). Every pixel value depends only on the scene, the options, the seed
// and the pixel's own position, so Region(roi) is bit-identical to Full()(roi); all arithmetic
// is integer or fixed-order floating point in this file, never a size-dependent library path.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "vergence/geometry/camera.h"
#include "vergence/imaging/options.h"
#include "vergence/imaging/scene.h"

namespace vergence::imaging {

// One camera's 8-bit image of a scene at one instant. Construction projects the disks (cheap);
// pixels are computed only when asked for. Thread-safe for concurrent Region calls.
class Frame {
 public:
  // Throws InputError for bad options, a bad scene or a camera without an image size.
  Frame(const geometry::Camera& cam, const Scene& scene, const Imaging& imaging,
        uint64_t noise_seed);

  int width() const { return width_; }
  int height() const { return height_; }
  // CV_8UC1 image of `roi` clipped to the image (may come back smaller, or empty); element
  // (r, c) is pixel (roi.x + c, roi.y + r) of the clipped roi.
  cv::Mat Region(const cv::Rect& roi) const;
  cv::Mat Full() const { return Region(cv::Rect(0, 0, width_, height_)); }

 private:
  struct Silhouette {
    std::vector<Eigen::Vector2d> polygon;  // pixels, closed implicitly
    double x_min, x_max, y_min, y_max;
    float radiance;
  };

  int width_, height_;
  Imaging imaging_;
  uint64_t seed_;
  float background_;
  std::vector<Silhouette> silhouettes_;  // nearest first
  std::vector<float> kernel_;            // blur taps for offsets -radius..radius; empty: none
};

}  // namespace vergence::imaging
