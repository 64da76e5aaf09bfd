#include "vergence/imaging/render.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <string>

#include "vergence/util/error.h"
#include "vergence/util/hash.h"

namespace vergence::imaging {
namespace {

constexpr double kMinDepthM = 1e-6;   // vertices nearer than this to the camera plane: not drawn
constexpr double kChordTolPx = 1e-3;  // distorted hull edges: chord vs curve
constexpr int kMaxSubdivisionDepth = 10;  // at most 1024 pieces per hull edge

// Standard normal (approximately): the sum of the 8 bytes of a hash, standardised (a byte has
// variance (256^2 - 1) / 12).
const double kInvByteSumSd = 1.0 / std::sqrt(8.0 * (256.0 * 256.0 - 1.0) / 12.0);
double GaussianFromHash(uint64_t h) {
  constexpr uint64_t kLow = 0x00FF00FF00FF00FFull;
  const uint64_t pairs = (h & kLow) + ((h >> 8) & kLow);  // four 16-bit lanes
  const double sum = static_cast<double>((pairs * 0x0001000100010001ull) >> 48);
  return (sum - 8 * 127.5) * kInvByteSumSd;
}

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain; counter-clockwise, collinear and repeated points removed.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && Cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && Cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k > 1 ? k - 1 : k);
  return h;
}

// Appends the distorted image of the normalised segment (a, b], subdivided until every chord is
// within kChordTolPx of the curve at its midpoint.
void AppendDistortedEdge(const geometry::Camera& cam, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b, const Eigen::Vector2d& pa,
                         const Eigen::Vector2d& pb, int depth, std::vector<Eigen::Vector2d>* out) {
  const Eigen::Vector2d m = 0.5 * (a + b);
  const Eigen::Vector2d pm = geometry::NormalizedToPixel(cam, m);
  if (depth < kMaxSubdivisionDepth && (pm - 0.5 * (pa + pb)).norm() > kChordTolPx) {
    AppendDistortedEdge(cam, a, m, pa, pm, depth + 1, out);
    AppendDistortedEdge(cam, m, b, pm, pb, depth + 1, out);
  } else {
    out->push_back(pb);
  }
}

// Whether the distortion still grows with the radius at xy (beyond, the polynomial model folds
// back and would draw the disk in the wrong place).
bool DistortionIsMonotonic(const std::vector<double>& distortion, const Eigen::Vector2d& xy) {
  if (xy.squaredNorm() < 1e-20) return true;  // on the optical axis
  constexpr double kStep = 1e-4;
  return geometry::Distort(distortion, (1 + kStep) * xy).norm() >
         geometry::Distort(distortion, xy).norm();
}

struct Edge {
  double x0, y0, y1, dxdy;  // from (x0, y0) to y1, x changing by dxdy per unit of y
  double y_lo, y_hi;
};

// Floor of a value well inside the int range (no libm call on baseline x86-64).
int FloorInt(double v) {
  const int i = static_cast<int>(v);
  return i - (i > v);
}

// Separable Gaussian blur of the radiance (ew x eh, the roi grown by the kernel's radius) into
// `blurred` (roi-sized), through `horizontal`; every output sums its taps in the same order
// (offsets -radius..). Returns the blurred rows and their stride (without a kernel: the
// radiance itself, stride ew).
const float* BlurRadiance(const std::vector<float>& kernel, const std::vector<float>& radiance,
                          int ew, int eh, const cv::Rect& roi, std::vector<float>& horizontal,
                          std::vector<float>& blurred, int* stride) {
  const int radius = static_cast<int>(kernel.size() / 2);
  *stride = ew;
  if (radius == 0) return radiance.data();
  const int taps = 2 * radius + 1;
  horizontal.assign(static_cast<size_t>(eh) * roi.width, 0.0f);
  for (int r = 0; r < eh; ++r) {
    const float* in = &radiance[static_cast<size_t>(r) * ew];
    float* o = &horizontal[static_cast<size_t>(r) * roi.width];
    for (int i = 0; i < taps; ++i) {
      const float w = kernel[i];
      for (int x = 0; x < roi.width; ++x) o[x] += w * in[x + i];
    }
  }
  blurred.assign(static_cast<size_t>(roi.height) * roi.width, 0.0f);
  for (int r = 0; r < roi.height; ++r) {
    float* o = &blurred[static_cast<size_t>(r) * roi.width];
    for (int i = 0; i < taps; ++i) {
      const float* in = &horizontal[static_cast<size_t>(r + i) * roi.width];
      const float w = kernel[i];
      for (int x = 0; x < roi.width; ++x) o[x] += w * in[x];
    }
  }
  *stride = roi.width;
  return blurred.data();
}

// Gain, brightness, noise, rounding (v + 0.5 clamped to 0..255, then truncated = rounded) of
// the blurred radiance into the 8-bit region; the noise of a pixel is hashed from its global
// index (`width`: the image's) and the seed.
void WriteEightBit(const float* src, int stride, const cv::Rect& roi, int width,
                   const Imaging& imaging, uint64_t seed, cv::Mat* out) {
  const double scale = 255.0 * imaging.gain;
  for (int r = 0; r < roi.height; ++r) {
    const uint64_t row_index = static_cast<uint64_t>(roi.y + r) * static_cast<uint64_t>(width);
    const float* in = src + static_cast<size_t>(r) * stride;
    uint8_t* o = out->ptr<uint8_t>(r);
    for (int c = 0; c < roi.width; ++c) {
      double v = scale * in[c] + imaging.brightness + 0.5;
      if (imaging.noise_sigma_dn > 0) {
        const uint64_t index = row_index + static_cast<uint64_t>(roi.x + c);
        v += imaging.noise_sigma_dn * GaussianFromHash(SplitMix64(seed ^ index));
      }
      o[c] = static_cast<uint8_t>(std::clamp(v, 0.0, 255.0));
    }
  }
}

// The plane coordinates (x, y) where the ray through pixel `uv` meets the plane, when it meets
// it in front of the camera.
std::optional<Eigen::Vector2d> OnPlane(const geometry::Camera& cam, const TexturedPlane& plane,
                                       const Eigen::Vector3d& normal, const Eigen::Vector2d& uv) {
  const Eigen::Vector2d xy = geometry::PixelToNormalized(cam, uv);
  const Eigen::Vector3d d = cam.R.transpose() * Eigen::Vector3d(xy.x(), xy.y(), 1.0);
  const double denom = normal.dot(d);
  if (!(denom < 0)) return std::nullopt;  // parallel, or meeting the plane's back
  const double t = normal.dot(plane.origin - cam.c) / denom;
  if (!(t > 0)) return std::nullopt;
  const Eigen::Vector3d q = cam.c + t * d - plane.origin;
  return Eigen::Vector2d(q.dot(plane.axis_x), q.dot(plane.axis_y));
}

// The pixel bounding box (x_min, y_min, x_max, y_max) of the plane's extent in the image: its
// outline sampled and projected (the whole image when part of it is behind the camera).
Eigen::Vector4d PlaneBoxPx(const geometry::Camera& cam, const TexturedPlane& plane,
                           const Eigen::Vector4d& extent) {
  constexpr int kPerEdge = 64;
  Eigen::Vector4d box(INFINITY, INFINITY, -INFINITY, -INFINITY);
  const Eigen::Vector2d c[4] = {{extent[0], extent[1]},
                                {extent[2], extent[1]},
                                {extent[2], extent[3]},
                                {extent[0], extent[3]}};
  for (int e = 0; e < 4; ++e) {
    for (int k = 0; k < kPerEdge; ++k) {
      const Eigen::Vector2d p =
          c[e] + (c[(e + 1) % 4] - c[e]) * (static_cast<double>(k) / kPerEdge);
      const Eigen::Vector3d r = plane.origin + p.x() * plane.axis_x + p.y() * plane.axis_y;
      const Eigen::Vector3d in_cam = cam.PointInCam(r);
      if (!(in_cam.z() > kMinDepthM) ||
          !DistortionIsMonotonic(cam.distortion, in_cam.head<2>() / in_cam.z())) {
        return Eigen::Vector4d(0, 0, cam.width, cam.height);
      }
      const Eigen::Vector2d uv = geometry::NormalizedToPixel(cam, in_cam.head<2>() / in_cam.z());
      box[0] = std::min(box[0], uv.x()), box[1] = std::min(box[1], uv.y());
      box[2] = std::max(box[2], uv.x()), box[3] = std::max(box[3], uv.y());
    }
  }
  return box;
}

}  // namespace

Frame::Frame(const geometry::Camera& cam, const Scene& scene, const Imaging& imaging,
             uint64_t noise_seed, const TexturedPlane* plane)
    : width_(cam.width),
      height_(cam.height),
      cam_(cam),
      imaging_(imaging),
      seed_(SplitMix64(noise_seed)),
      background_(static_cast<float>(scene.background)) {
  imaging.Check();
  scene.Check();
  Require(cam.width > 0 && cam.height > 0,
          "camera '" + cam.name + "' needs an image size to be rendered", "", 0, "image_size");

  std::vector<std::pair<double, Silhouette>> by_depth;
  for (const Disk& disk : scene.disks) {
    std::vector<Eigen::Vector2d> xy;
    double depth = 0;
    bool in_front = true;  // and inside the distortion model's valid range
    for (const Eigen::Vector3d& v : disk.Vertices()) {
      const Eigen::Vector3d p = cam.PointInCam(v);
      in_front = in_front && p.z() > kMinDepthM;
      xy.emplace_back(p.x() / p.z(), p.y() / p.z());
      in_front = in_front && DistortionIsMonotonic(cam.distortion, xy.back());
      depth += p.z();
    }
    if (!in_front) continue;
    const std::vector<Eigen::Vector2d> hull = ConvexHull(xy);
    if (hull.size() < 3) continue;
    Silhouette s;
    std::vector<Eigen::Vector2d> px(hull.size());
    for (size_t i = 0; i < hull.size(); ++i) px[i] = geometry::NormalizedToPixel(cam, hull[i]);
    for (size_t i = 0; i < hull.size(); ++i) {
      const size_t j = (i + 1) % hull.size();
      AppendDistortedEdge(cam, hull[i], hull[j], px[i], px[j], 0, &s.polygon);
    }
    s.x_min = s.x_max = s.polygon[0].x();
    s.y_min = s.y_max = s.polygon[0].y();
    for (const Eigen::Vector2d& p : s.polygon) {
      s.x_min = std::min(s.x_min, p.x()), s.x_max = std::max(s.x_max, p.x());
      s.y_min = std::min(s.y_min, p.y()), s.y_max = std::max(s.y_max, p.y());
    }
    s.radiance = static_cast<float>(disk.reflectance);
    by_depth.emplace_back(depth, std::move(s));
  }
  if (plane) {
    Require(plane->texture != nullptr, "a textured plane needs a texture", "", 0, "plane");
    Require(plane->supersample >= 1 && plane->supersample <= 32,
            "expected 1 to 32 samples a side, got " + std::to_string(plane->supersample), "", 0,
            "supersample");
    Require(plane->origin.allFinite() && std::abs(plane->axis_x.norm() - 1) < 1e-9 &&
                std::abs(plane->axis_y.norm() - 1) < 1e-9 &&
                std::abs(plane->axis_x.dot(plane->axis_y)) < 1e-9,
            "expected a finite origin and orthonormal axes", "", 0, "plane");
    const Eigen::Vector3d normal = plane->axis_x.cross(plane->axis_y);
    if (normal.dot(cam.c - plane->origin) > 0) {  // seen from its front
      plane_ = *plane;
      plane_box_px_ = PlaneBoxPx(cam, *plane, plane->texture->Extent());
    }
  }
  std::stable_sort(by_depth.begin(), by_depth.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [depth, s] : by_depth) silhouettes_.push_back(std::move(s));

  if (imaging.blur_sigma_px > 0) {
    const int radius = static_cast<int>(std::ceil(3 * imaging.blur_sigma_px));
    std::vector<double> w(radius + 1);
    double sum = 0;
    for (int i = 0; i <= radius; ++i) {
      w[i] = std::exp(-0.5 * i * i / (imaging.blur_sigma_px * imaging.blur_sigma_px));
      sum += (i == 0 ? 1 : 2) * w[i];
    }
    for (int i = -radius; i <= radius; ++i)
      kernel_.push_back(static_cast<float>(w[std::abs(i)] / sum));
  }
}

void Frame::DrawPlane(int ex0, int ey0, int ew, int eh, std::vector<float>* radiance) const {
  const int xa = std::max(ex0, static_cast<int>(std::floor(plane_box_px_[0])) - 1);
  const int ya = std::max(ey0, static_cast<int>(std::floor(plane_box_px_[1])) - 1);
  const int xb = std::min(ex0 + ew - 1, static_cast<int>(std::ceil(plane_box_px_[2])) + 1);
  const int yb = std::min(ey0 + eh - 1, static_cast<int>(std::ceil(plane_box_px_[3])) + 1);
  if (xa > xb || ya > yb) return;
  const PlaneTexture& texture = *plane_->texture;
  const Eigen::Vector4d extent = texture.Extent();
  const Eigen::Vector3d normal = plane_->axis_x.cross(plane_->axis_y);
  // The plane coordinates of every pixel corner of the rows: corner (i, j) is at pixel
  // (xa - 0.5 + i, ya - 0.5 + j).
  const int cw = xb - xa + 2, ch = yb - ya + 2;
  std::vector<Eigen::Vector2d> corner(static_cast<size_t>(cw) * ch);
  std::vector<uint8_t> valid(corner.size(), 0);
  for (int j = 0; j < ch; ++j) {
    for (int i = 0; i < cw; ++i) {
      const auto p = OnPlane(cam_, *plane_, normal, Eigen::Vector2d(xa - 0.5 + i, ya - 0.5 + j));
      const size_t k = static_cast<size_t>(j) * cw + i;
      if (p) corner[k] = *p, valid[k] = 1;
    }
  }
  auto inside = [&](const Eigen::Vector2d& p) {
    return p.x() >= extent[0] && p.x() <= extent[2] && p.y() >= extent[1] && p.y() <= extent[3];
  };
  const int S = plane_->supersample;
  const float inv_samples = 1.0f / static_cast<float>(S * S);
  for (int y = ya; y <= yb; ++y) {
    float* row = &(*radiance)[static_cast<size_t>(y - ey0) * ew];
    for (int x = xa; x <= xb; ++x) {
      const size_t k00 = static_cast<size_t>(y - ya) * cw + (x - xa), k10 = k00 + 1, k01 = k00 + cw,
                   k11 = k01 + 1;
      if (!(valid[k00] && valid[k10] && valid[k01] && valid[k11])) continue;
      const Eigen::Vector2d &c00 = corner[k00], &c10 = corner[k10], &c01 = corner[k01],
                            &c11 = corner[k11];
      const double x0 = std::min({c00.x(), c10.x(), c01.x(), c11.x()}),
                   x1 = std::max({c00.x(), c10.x(), c01.x(), c11.x()}),
                   y0 = std::min({c00.y(), c10.y(), c01.y(), c11.y()}),
                   y1 = std::max({c00.y(), c10.y(), c01.y(), c11.y()});
      if (x1 < extent[0] || x0 > extent[2] || y1 < extent[1] || y0 > extent[3]) continue;
      float value = 0;
      if (x0 >= extent[0] && x1 <= extent[2] && y0 >= extent[1] && y1 <= extent[3] &&
          texture.Uniform(x0, y0, x1, y1, &value)) {
        row[x - ex0] = value;
        continue;
      }
      // A skewed grid: sample (a, b) at ((a + (b + 0.5) / S) / S, (b + (a + 0.5) / S) / S), so
      // that the S^2 samples have S^2 distinct positions along both axes and an edge near
      // either axis is located to 1 / S^2 of a pixel, not 1 / S.
      float sum = 0;
      for (int b = 0; b < S; ++b) {
        for (int a = 0; a < S; ++a) {
          const double u = (a + (b + 0.5) / S) / S, v = (b + (a + 0.5) / S) / S;
          const Eigen::Vector2d p =
              (1 - v) * ((1 - u) * c00 + u * c10) + v * ((1 - u) * c01 + u * c11);
          sum += inside(p) ? texture.Radiance(p.x(), p.y()) : background_;
        }
      }
      row[x - ex0] = sum * inv_samples;
    }
  }
}

// The area coverage stays whole here on purpose: one pass over the region keeps the per-strip
// coverage state in locals of the hot loop (the image-mode servo renders two cameras every
// frame; bench_imaging); the blur and the 8-bit conversion are BlurRadiance and WriteEightBit,
// on the same per-thread buffers.
cv::Mat Frame::Region(const cv::Rect& roi_in) const {
  const cv::Rect roi = roi_in & cv::Rect(0, 0, width_, height_);
  cv::Mat out(roi.height, roi.width, CV_8UC1);
  if (roi.empty()) return out;

  // The radiance is rendered on the roi grown by the blur radius (beyond the image if need be).
  const int radius = static_cast<int>(kernel_.size() / 2);
  const int ex0 = roi.x - radius, ey0 = roi.y - radius;
  const int ew = roi.width + 2 * radius, eh = roi.height + 2 * radius;
  const int x_end = ex0 + ew;  // one past the last rendered column
  const double top = ey0 - 0.5, bottom = ey0 + eh - 0.5;

  // Per silhouette, the polygon edges that reach the rendered rows.
  struct Active {
    const Silhouette* s;
    std::vector<Edge> edges, in_row;
  };
  std::vector<Active> active;
  for (const Silhouette& s : silhouettes_) {
    if (s.x_max < ex0 - 0.5 || s.x_min > x_end - 0.5 || s.y_max < top || s.y_min > bottom) continue;
    Active a{&s, {}, {}};
    const size_t n = s.polygon.size();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d& p = s.polygon[i];
      const Eigen::Vector2d& q = s.polygon[(i + 1) % n];
      const double lo = std::min(p.y(), q.y()), hi = std::max(p.y(), q.y());
      if (p.y() == q.y() || hi < top || lo > bottom) continue;
      a.edges.push_back({p.x(), p.y(), q.y(), (q.x() - p.x()) / (q.y() - p.y()), lo, hi});
    }
    active.push_back(std::move(a));
  }

  // Area coverage: the pixel row is cut into N = S^2 strips; on the centre line of each, the
  // covered part of every pixel is exact (the silhouette's span [xa, xb) intersected with the
  // pixel's [x - 0.5, x + 0.5)). full[d][x] counts the strips that cover pixel x entirely, as an
  // integer difference array; part[d][x] sums the partial lengths, in strip order. Both use
  // global coordinates only, so a pixel's coverage does not depend on the roi.
  // The three image-sized buffers are kept per thread from call to call: a tracker asks for
  // hundreds of regions a run, and fresh buffers of that size are fresh pages from the kernel
  // every time (page faults were a third of an image-mode servo run).
  thread_local std::vector<float> radiance, horizontal, blurred;
  radiance.assign(static_cast<size_t>(ew) * eh, background_);
  if (plane_) DrawPlane(ex0, ey0, ew, eh, &radiance);
  std::vector<std::vector<int>> full(active.size(), std::vector<int>(ew + 1));
  std::vector<std::vector<double>> part(active.size(), std::vector<double>(ew));
  std::vector<double> xs;
  std::vector<float> under;
  std::vector<std::pair<double, double>> covered, pieces, next;
  const int strips = imaging_.supersample * imaging_.supersample;
  const double inv_strips = 1.0 / strips;
  auto add_span = [&](size_t d, double p0, double p1) {
    // Pixels x0, x1 hold the ends (x1 = x_end when p1 is the rows' right end). An end on a
    // pixel boundary (as where the rows are clipped) makes that pixel a full one, exactly as in
    // a larger roi.
    const int x0 = FloorInt(p0 + 0.5), x1 = FloorInt(p1 + 0.5);
    if (x0 == x1) {
      part[d][x0 - ex0] += p1 - p0;
      return;
    }
    int first_full = x0;
    if (p0 != x0 - 0.5) part[d][x0 - ex0] += x0 + 0.5 - p0, ++first_full;
    if (p1 != x1 - 0.5) part[d][x1 - ex0] += p1 - (x1 - 0.5);
    ++full[d][first_full - ex0], --full[d][x1 - ex0];
  };
  for (int r = 0; r < eh; ++r) {
    const int y = ey0 + r;
    bool any = false;
    for (Active& a : active) {
      a.in_row.clear();
      for (const Edge& e : a.edges)
        if (e.y_lo <= y + 0.5 && e.y_hi >= y - 0.5) a.in_row.push_back(e);
      any = any || !a.in_row.empty();
    }
    if (!any) continue;
    for (size_t d = 0; d < active.size(); ++d) {
      std::fill(full[d].begin(), full[d].end(), 0);
      std::fill(part[d].begin(), part[d].end(), 0.0);
    }
    for (int m = 0; m < strips; ++m) {
      const double yc = y - 0.5 + (m + 0.5) * inv_strips;
      covered.clear();
      for (size_t d = 0; d < active.size(); ++d) {
        xs.clear();
        for (const Edge& e : active[d].in_row)
          if ((e.y0 <= yc) != (e.y1 <= yc)) xs.push_back(e.x0 + (yc - e.y0) * e.dxdy);
        if (xs.size() == 2) {
          if (xs[1] < xs[0]) std::swap(xs[0], xs[1]);
        } else {
          std::sort(xs.begin(), xs.end());
        }
        for (size_t i = 0; i + 1 < xs.size(); i += 2) {
          const double xa = std::max(xs[i], ex0 - 0.5), xb = std::min(xs[i + 1], x_end - 0.5);
          if (!(xa < xb)) continue;
          if (covered.empty()) {
            add_span(d, xa, xb);
          } else {
            pieces.assign(1, {xa, xb});
            for (const auto& [c0, c1] : covered) {
              next.clear();
              for (const auto& [p0, p1] : pieces) {
                if (c1 <= p0 || c0 >= p1) {
                  next.push_back({p0, p1});
                  continue;
                }
                if (p0 < c0) next.push_back({p0, c0});
                if (c1 < p1) next.push_back({c1, p1});
              }
              pieces.swap(next);
            }
            for (const auto& [p0, p1] : pieces) add_span(d, p0, p1);
          }
          covered.push_back({xa, xb});
        }
      }
    }
    float* row = &radiance[static_cast<size_t>(r) * ew];
    // Under the disks: the background, or the plane's radiance per pixel.
    if (plane_) under.assign(row, row + ew);
    for (size_t d = 0; d < active.size(); ++d) {
      std::partial_sum(full[d].begin(), full[d].end(), full[d].begin());
      const float contrast = active[d].s->radiance - background_;
      if (plane_) {
        for (int x = 0; x < ew; ++x)
          row[x] += (active[d].s->radiance - under[x]) *
                    static_cast<float>((full[d][x] + part[d][x]) * inv_strips);
        continue;
      }
      for (int x = 0; x < ew; ++x)
        row[x] += contrast * static_cast<float>((full[d][x] + part[d][x]) * inv_strips);
    }
  }

  int stride = ew;
  const float* src = BlurRadiance(kernel_, radiance, ew, eh, roi, horizontal, blurred, &stride);
  WriteEightBit(src, stride, roi, width_, imaging_, seed_, &out);
  return out;
}

}  // namespace vergence::imaging
