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
// A textured plane (TexturedPlane, e.g. a calibration board) replaces the background where it
// is seen from its front side: each pixel's footprint on the plane comes from its four corners
// (pixel -> normalised through the inverse distortion -> ray -> plane), and its radiance is the
// footprint's average, from S^2 samples (S = TexturedPlane::supersample, on a skewed grid: S^2
// distinct positions along each axis) placed by bilinear interpolation of the corners' plane
// coordinates (exact to second order in the pixel's size;
// the projective map's curvature over one pixel is far below 1e-3 px for a board a few pixels
// per millimetre away), or a single value where the texture says the footprint's bounding box
// has one radiance. Disks are drawn over the plane (occluders in front of it: their coverage
// replaces the plane's radiance), whatever their depth.
//
// Noise: z(i, j) is a deterministic function of (noise_seed, j * width + i): splitmix64 of the
// pair, whose 8 bytes are summed and standardised (Irwin-Hall of 8 discrete uniforms: mean 0,
// variance 1, within +-4.9). Every pixel value depends only on the scene, the options, the seed
// and the pixel's own position, so Region(roi) is bit-identical to Full()(roi); all arithmetic
// is integer or fixed-order floating point in this file, never a size-dependent library path.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "vergence/geometry/camera.h"
#include "vergence/imaging/options.h"
#include "vergence/imaging/scene.h"

namespace vergence::imaging {

// The radiance of a plane's texture at plane coordinates (x, y), metres, 0..1. Thread-safe.
class PlaneTexture {
 public:
  virtual ~PlaneTexture() = default;
  // The extent of the texture: the plane is seen for x in [x_min, x_max], y in [y_min, y_max].
  virtual Eigen::Vector4d Extent() const = 0;  // x_min, y_min, x_max, y_max
  virtual float Radiance(double x, double y) const = 0;
  // Whether the whole box [x0, x1] x [y0, y1] (inside the extent) has one radiance, which is
  // then `*value`; false when unsure.
  virtual bool Uniform(double x0, double y0, double x1, double y1, float* value) const = 0;
};

// A plane in W: the point origin + x axis_x + y axis_y has the texture's radiance at (x, y);
// its front faces axis_x x axis_y (seen from behind, it is not drawn).
struct TexturedPlane {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_x = Eigen::Vector3d::UnitX(),
                  axis_y = Eigen::Vector3d::UnitY();  // unit, orthogonal
  std::shared_ptr<const PlaneTexture> texture;
  int supersample = 8;  // S: S x S samples in a pixel whose footprint is not uniform, 1..32
};

// One camera's 8-bit image of a scene at one instant. Construction projects the disks (cheap);
// pixels are computed only when asked for. Thread-safe for concurrent Region calls.
class Frame {
 public:
  // Throws InputError for bad options, a bad scene or a camera without an image size.
  // With `plane` (optional), the plane is drawn over the background and under the disks.
  Frame(const geometry::Camera& cam, const Scene& scene, const Imaging& imaging,
        uint64_t noise_seed, const TexturedPlane* plane = nullptr);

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

  // The plane's radiance over the rendered rows (ew x eh from ex0, ey0) into `radiance`.
  void DrawPlane(int ex0, int ey0, int ew, int eh, std::vector<float>* radiance) const;

  int width_, height_;
  geometry::Camera cam_;
  std::optional<TexturedPlane> plane_;
  Eigen::Vector4d plane_box_px_ = Eigen::Vector4d::Zero();  // x_min, y_min, x_max, y_max
  Imaging imaging_;
  uint64_t seed_;
  float background_;
  std::vector<Silhouette> silhouettes_;  // nearest first
  std::vector<float> kernel_;            // blur taps for offsets -radius..radius; empty: none
};

}  // namespace vergence::imaging
