// The options of the rendered-image front: how a camera images the scene (gain, brightness,
// blur, noise) and how the corner tracker searches. Plain data, checked here, so that the
// servo loop can hold and check them without loading the renderer (render.h, tracker.h).
#pragma once

namespace vergence::imaging {

// Per camera: the paper's main systematic error is a different gain/brightness per camera.
struct Imaging {
  double gain = 1.0;            // DN = 255 * gain * radiance + brightness + noise, rounded, 0..255
  double brightness = 0.0;      // DN offset (any sign)
  double blur_sigma_px = 0.7;   // optics blur (Gaussian, pixels), 0..50; 0 = none
  double noise_sigma_dn = 1.5;  // sensor noise (Gaussian, DN); 0 = none
  int supersample = 4;  // anti-aliasing: area coverage from supersample^2 strips per pixel row
  // Throws InputError for a non-finite value, a negative gain, blur or noise, a blur above 50 px,
  // or supersample outside 1..16.
  void Check() const;
};

struct TrackerOptions {
  int segment_px = 20;          // length of each tracked edge segment (one sample per px)
  int search_px = 10;           // search range perpendicular to each edge (and the corner's move)
  double min_contrast_dn = 15;  // an edge point needs at least this step across the edge
  int min_edge_points = 8;      // per segment, else the track is lost
  // Throws InputError unless segment_px in 3..500, search_px in 1..500, min_contrast_dn >= 0
  // and finite, and min_edge_points in 2..segment_px.
  void Check() const;
};

}  // namespace vergence::imaging
