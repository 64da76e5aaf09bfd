#include "vergence/imaging/tracker.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "vergence/util/error.h"
#include "vergence/util/statistics.h"

namespace vergence::imaging {
namespace {

constexpr double kEdgeStartPx = 2.0;     // first edge sample this far from the corner
constexpr int kHalfWindowPx = 4;         // edge window: plateaus and area within +-4 px of the peak
constexpr double kMaxAreaShiftPx = 1.5;  // area estimate vs gradient peak: beyond = not an edge
constexpr double kOutlierMads = 3.0;     // outliers: beyond 3 robust sigmas ...
constexpr double kMinOutlierPx = 0.5;    // ... but never closer than this
const double kMinSinAngle = std::sin(15.0 * std::numbers::pi / 180);
const double kAcquireCosTol = std::cos(30.0 * std::numbers::pi / 180);
constexpr double kApproxEpsPx = 2.0;  // AcquireCorner: polygon approximation tolerance
constexpr int kBorderPx = 2;          // AcquireCorner: vertices this near the window border

Eigen::Vector2d Perp(const Eigen::Vector2d& d) { return {-d.y(), d.x()}; }
double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Bilinear reads of an 8-bit region whose top-left pixel is (x0, y0) in the image.
struct Sampler {
  cv::Mat image;
  int x0, y0;
  bool At(const Eigen::Vector2d& p, float* value) const {
    const double fx = p.x() - x0, fy = p.y() - y0;
    if (!(fx >= 0 && fy >= 0)) return false;
    const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);  // floor, as fx, fy >= 0
    if (ix + 1 >= image.cols || iy + 1 >= image.rows) return false;
    const float ax = static_cast<float>(fx - ix), ay = static_cast<float>(fy - iy);
    const uint8_t* r0 = image.ptr<uint8_t>(iy) + ix;
    const uint8_t* r1 = r0 + image.step[0];
    const float top = r0[0] + ax * (r0[1] - r0[0]);
    const float bottom = r1[0] + ax * (r1[1] - r1[0]);
    *value = top + ay * (bottom - top);
    return true;
  }
};

struct Line {
  Eigen::Vector2d point, dir;
};

// Total least squares line through the points selected by `use`.
Line FitLine(const std::vector<Eigen::Vector2d>& p, const std::vector<bool>& use) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  int n = 0;
  for (size_t i = 0; i < p.size(); ++i)
    if (use[i]) mean += p[i], ++n;
  mean /= n;
  double sxx = 0, sxy = 0, syy = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (!use[i]) continue;
    const Eigen::Vector2d q = p[i] - mean;
    sxx += q.x() * q.x(), sxy += q.x() * q.y(), syy += q.y() * q.y();
  }
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  return {mean, Eigen::Vector2d(std::cos(angle), std::sin(angle))};
}

// The edge along direction d from corner c, dark side towards +n.
std::optional<Line> FitEdge(const Sampler& img, const Eigen::Vector2d& c, const Eigen::Vector2d& d,
                            const Eigen::Vector2d& n, const TrackerOptions& o) {
  const int half = o.search_px + kHalfWindowPx, len = 2 * half + 1;
  std::vector<float> profile(len), grad(len);
  std::vector<Eigen::Vector2d> points;
  points.reserve(o.segment_px);
  for (int t = 0; t < o.segment_px; ++t) {
    const Eigen::Vector2d q = c + (kEdgeStartPx + t) * d;
    bool inside = true;
    for (int j = 0; j < len && inside; ++j) inside = img.At(q + (j - half) * n, &profile[j]);
    if (!inside) continue;
    for (int j = 1; j + 1 < len; ++j) grad[j] = 0.5f * (profile[j + 1] - profile[j - 1]);
    // Strongest falling step with its window inside the profile, i.e. |s| <= search_px.
    int best = kHalfWindowPx;
    for (int j = kHalfWindowPx; j < len - kHalfWindowPx; ++j)
      if (grad[j] < grad[best]) best = j;
    if (!(grad[best] < 0 && grad[best] <= grad[best - 1] && grad[best] <= grad[best + 1])) continue;
    const int lo = best - kHalfWindowPx, hi = best + kHalfWindowPx;
    const double bright = profile[lo], dark = profile[hi];
    if (bright - dark < o.min_contrast_dn) continue;
    // Area: the ideal step between the two plateaus with the same integral (trapezoid rule).
    double area = -0.5 * (bright + dark);
    for (int j = lo; j <= hi; ++j) area += profile[j];
    const double edge = lo + (area - dark * (hi - lo)) / (bright - dark);
    if (std::abs(edge - best) > kMaxAreaShiftPx) continue;
    points.push_back(q + (edge - half) * n);
  }
  if (static_cast<int>(points.size()) < o.min_edge_points) return std::nullopt;

  std::vector<bool> use(points.size(), true);
  Line line = FitLine(points, use);
  std::vector<double> residual(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    residual[i] = std::abs(Perp(line.dir).dot(points[i] - line.point));
  const double limit = std::max(kOutlierMads * 1.4826 * util::UpperMedian(residual), kMinOutlierPx);
  int inliers = 0;
  for (size_t i = 0; i < points.size(); ++i) inliers += (use[i] = residual[i] <= limit);
  if (inliers < o.min_edge_points) return std::nullopt;
  if (inliers < static_cast<int>(points.size())) line = FitLine(points, use);
  if (line.dir.dot(d) < 0) line.dir = -line.dir;
  return line;
}

}  // namespace

cv::Rect MeasurementWindow(const Corner& p, const TrackerOptions& o) {
  const double reach = o.search_px + kHalfWindowPx;
  Eigen::Vector2d lo = p.uv, hi = p.uv;
  for (const Eigen::Vector2d& d : {p.dir_a, p.dir_b}) {
    for (double t : {kEdgeStartPx, kEdgeStartPx + o.segment_px - 1}) {
      for (double s : {-reach, reach}) {
        const Eigen::Vector2d q = p.uv + t * d + s * Perp(d);
        lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
      }
    }
  }
  const int x0 = static_cast<int>(std::floor(lo.x())) - 1;
  const int y0 = static_cast<int>(std::floor(lo.y())) - 1;
  const int x1 = static_cast<int>(std::floor(hi.x())) + 2;
  const int y1 = static_cast<int>(std::floor(hi.y())) + 2;
  return cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}

std::optional<Corner> MeasureCorner(const Frame& frame, const Corner& p, const TrackerOptions& o) {
  constexpr double kFarPx = 1e6;  // predictions this far out (or not finite): nothing to see
  if (!(p.uv.allFinite() && p.dir_a.allFinite() && p.dir_b.allFinite()) ||
      p.uv.cwiseAbs().maxCoeff() > kFarPx)
    return std::nullopt;
  const cv::Rect roi = MeasurementWindow(p, o) & cv::Rect(0, 0, frame.width(), frame.height());
  if (roi.empty()) return std::nullopt;
  const Sampler img{frame.Region(roi), roi.x, roi.y};
  // Normals into the wedge between the two edges (the dark disk).
  Eigen::Vector2d na = Perp(p.dir_a), nb = Perp(p.dir_b);
  if (na.dot(p.dir_b) < 0) na = -na;
  if (nb.dot(p.dir_a) < 0) nb = -nb;
  const auto a = FitEdge(img, p.uv, p.dir_a, na, o);
  if (!a) return std::nullopt;
  const auto b = FitEdge(img, p.uv, p.dir_b, nb, o);
  if (!b) return std::nullopt;
  const double sin_angle = Cross(a->dir, b->dir);
  if (std::abs(sin_angle) < kMinSinAngle) return std::nullopt;
  const double lambda = Cross(b->point - a->point, b->dir) / sin_angle;
  const Eigen::Vector2d uv = a->point + lambda * a->dir;
  if ((a->point - uv).dot(a->dir) <= 0 || (b->point - uv).dot(b->dir) <= 0) return std::nullopt;
  return Corner{uv, a->dir, b->dir};
}

CornerTracker::CornerTracker(const TrackerOptions& o) : options_(o) { o.Check(); }

void CornerTracker::Init(const Corner& c) {
  Require(c.uv.allFinite() && c.dir_a.allFinite() && c.dir_b.allFinite(),
          "expected a finite corner", "", 0, "corner");
  Require(c.dir_a.norm() > 0 && c.dir_b.norm() > 0 &&
              std::abs(Cross(c.dir_a.normalized(), c.dir_b.normalized())) >= kMinSinAngle,
          "expected two non-zero edge directions at least 15 deg apart", "", 0, "corner.dir");
  corner_ = Corner{c.uv, c.dir_a.normalized(), c.dir_b.normalized()};
  lost_ = false;
}

bool CornerTracker::Update(const Frame& frame) {
  if (lost_) return false;
  std::optional<Corner> m = MeasureCorner(frame, corner_, options_);
  if (m && (m->uv - corner_.uv).norm() > 1.0) {
    if (auto again = MeasureCorner(frame, *m, options_)) m = again;
  }
  if (!m || (m->uv - corner_.uv).norm() > options_.search_px + 1) {
    lost_ = true;
    return false;
  }
  corner_ = *m;
  return true;
}

std::optional<Corner> AcquireCorner(const Frame& frame, const cv::Rect& window,
                                    const Corner& expected, const TrackerOptions& o) {
  o.Check();
  const cv::Rect win = window & cv::Rect(0, 0, frame.width(), frame.height());
  if (win.width < 2 * kBorderPx + 3 || win.height < 2 * kBorderPx + 3) return std::nullopt;
  const cv::Mat image = frame.Region(win);
  cv::Mat dark;
  cv::threshold(image, dark, 0, 255, cv::THRESH_BINARY_INV | cv::THRESH_OTSU);
  const int dark_pixels = cv::countNonZero(dark);
  if (dark_pixels == 0 || dark_pixels == image.rows * image.cols) return std::nullopt;
  const double dark_mean = cv::mean(image, dark)[0], bright_mean = cv::mean(image, ~dark)[0];
  if (bright_mean - dark_mean < o.min_contrast_dn) return std::nullopt;

  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(dark.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const Eigen::Vector2d ea = expected.dir_a.normalized(), eb = expected.dir_b.normalized();
  std::optional<Corner> best;
  for (const std::vector<cv::Point>& contour : contours) {
    std::vector<cv::Point> poly;
    cv::approxPolyDP(contour, poly, kApproxEpsPx, true);
    const int n = static_cast<int>(poly.size());
    if (n < 3) continue;
    for (int i = 0; i < n; ++i) {
      const cv::Point& v = poly[i];
      if (v.x < kBorderPx || v.y < kBorderPx || v.x >= win.width - kBorderPx ||
          v.y >= win.height - kBorderPx)
        continue;
      const Eigen::Vector2d here(v.x, v.y);
      const Eigen::Vector2d to_next =
          (Eigen::Vector2d(poly[(i + 1) % n].x, poly[(i + 1) % n].y) - here).normalized();
      const Eigen::Vector2d to_prev =
          (Eigen::Vector2d(poly[(i + n - 1) % n].x, poly[(i + n - 1) % n].y) - here).normalized();
      Eigen::Vector2d da, db;
      if (to_next.dot(ea) >= kAcquireCosTol && to_prev.dot(eb) >= kAcquireCosTol) {
        da = to_next, db = to_prev;
      } else if (to_prev.dot(ea) >= kAcquireCosTol && to_next.dot(eb) >= kAcquireCosTol) {
        da = to_prev, db = to_next;
      } else {
        continue;
      }
      // Convex: the dark region lies inside the wedge.
      const Eigen::Vector2d inside = here + 3.0 * (da + db).normalized();
      const int ix = static_cast<int>(std::lround(inside.x()));
      const int iy = static_cast<int>(std::lround(inside.y()));
      if (ix < 0 || iy < 0 || ix >= win.width || iy >= win.height || dark.at<uint8_t>(iy, ix) == 0)
        continue;
      const Corner candidate{here + Eigen::Vector2d(win.x, win.y), da, db};
      if (!best ||
          (candidate.uv - expected.uv).squaredNorm() < (best->uv - expected.uv).squaredNorm())
        best = candidate;
    }
  }
  if (!best) return std::nullopt;
  std::optional<Corner> refined = MeasureCorner(frame, *best, o);
  if (refined) {
    if (auto again = MeasureCorner(frame, *refined, o)) refined = again;
  }
  if (!refined || (refined->uv - best->uv).norm() > o.search_px) return std::nullopt;
  return refined;
}

}  // namespace vergence::imaging
