// Sub-pixel tracking of a disk corner as the intersection of two tracked edge segments (the
// paper's tracker: 20 px segments searched +-10 px at 18.5 Hz, hence at most ~185 px/s).
//
// One measurement (MeasureCorner) from a predicted corner c with edge directions d_a, d_b:
//   for each edge d (normal n: perpendicular to d, towards the other edge, i.e. into the dark
//   disk), sample segment_px points q_t = c + t d, t = 2, 3, .. px; through each, a bilinear
//   1-D intensity profile I(s) along n at s = -(search_px + 4) .. search_px + 4 (1 px steps);
//   the edge is at the most negative central-difference gradient (bright outside, dark inside)
//   with |s| <= search_px, kept when the step between the plateaus I(s - 4) - I(s + 4) is at
//   least min_contrast_dn, and located to sub-pixel accuracy by its area: the position of the
//   ideal step between the two plateaus with the same integral over s +- 4 (trapezoid rule).
//   Unlike a parabola through the gradient peak (up to 0.10 px of phase-dependent bias per
//   point here), this is unbiased for any symmetric blur narrower than ~1.5 px (<= 0.011 px);
//   fit a line to the edge points (total least squares), drop points farther than
//   max(3 * 1.4826 * median residual, 0.5 px) and refit once; an edge needs min_edge_points;
//   the corner is the intersection of the two lines (angle between them >= 15 deg, and each
//   edge's points on the far side of the corner); the new directions are the lines' directions.
// CornerTracker predicts with the last position (no velocity), so a corner that moves more than
// about search_px per frame is lost: trackable speed ~ search_px x frame rate. After a frame
// that moved the corner by more than 1 px it measures once more from the new estimate (same
// frame, so the capture range is unchanged) to remove the bias of a stale prediction.
#pragma once

#include <opencv2/core.hpp>
#include <optional>

#include "vergence/imaging/options.h"
#include "vergence/imaging/render.h"
#include "vergence/imaging/scene.h"

namespace vergence::imaging {

// The pixel rectangle (not clipped to the image) that MeasureCorner reads for `predicted`: the
// bounding box of every profile sample plus one pixel. With the default options 39 x 39 px for
// an axis-aligned corner (reaching 15 px behind it and 24 px along its edges), at most 54 x 41.
cv::Rect MeasurementWindow(const Corner& predicted, const TrackerOptions& o);

// One measurement of the corner near `predicted` (directions must be unit and not parallel).
// Profiles that leave the image are skipped, so near the border an edge may lack points.
// nullopt when an edge has fewer than min_edge_points, the fit is not a corner, or `predicted`
// is not finite.
std::optional<Corner> MeasureCorner(const Frame& frame, const Corner& predicted,
                                    const TrackerOptions& o);

class CornerTracker {
 public:
  explicit CornerTracker(const TrackerOptions& o = {});  // throws InputError (o.Check())

  // Start (or restart) tracking at a known corner; clears lost(). Throws InputError for a
  // non-finite corner or zero / parallel directions (normalised here).
  void Init(const Corner& c);
  // One frame: true and corner() updated when both edges are found within search range; false
  // = lost (corner() keeps the last good value). A lost (or never initialised) tracker stays lost
  // until Init: Update returns false without looking at the frame.
  bool Update(const Frame& frame);
  bool lost() const { return lost_; }
  const Corner& corner() const { return corner_; }
  const TrackerOptions& options() const { return options_; }

 private:
  TrackerOptions options_;
  Corner corner_;
  bool lost_ = true;
};

// Reacquisition after a loss: finds, inside `window`, the corner of a dark region (disk
// silhouette) whose two edge directions match `expected`'s (within 30 deg, either labelling; the
// result keeps expected's a/b labels) and that lies closest to expected.uv; nullopt when none.
// Otsu threshold of the window (nullopt when the two classes differ by < min_contrast_dn),
// outer contours, polygon approximation (2 px), convex vertices not on the window border, then
// MeasureCorner twice from the chosen vertex for sub-pixel accuracy.
std::optional<Corner> AcquireCorner(const Frame& frame, const cv::Rect& window,
                                    const Corner& expected, const TrackerOptions& o);

}  // namespace vergence::imaging
