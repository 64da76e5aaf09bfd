#include "vergence/imaging/render.h"

#include <algorithm>
#include <cmath>
#include <numeric>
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

}  // namespace

Frame::Frame(const geometry::Camera& cam, const Scene& scene, const Imaging& imaging,
             uint64_t noise_seed)
    : width_(cam.width),
      height_(cam.height),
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
  std::vector<std::vector<int>> full(active.size(), std::vector<int>(ew + 1));
  std::vector<std::vector<double>> part(active.size(), std::vector<double>(ew));
  std::vector<double> xs;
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
    for (size_t d = 0; d < active.size(); ++d) {
      std::partial_sum(full[d].begin(), full[d].end(), full[d].begin());
      const float contrast = active[d].s->radiance - background_;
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
