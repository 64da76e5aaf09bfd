// Stability maps: M(r, q, q̂) evaluated over a grid of set points.
//
// Grid order: x fastest, then y, then z: index = (iz * ny + iy) * nx + ix. A plane
// slice is a grid with one axis of a single sample; the planar problem uses y = 0.
// The stability pass (closed-form criteria, no eigenvalues) is what compute_seconds and
// points_per_second measure: one pass over the grid that writes every flag of a row (reason,
// valid, stable, visible) and counts the row while it is in cache (StabilityMap::tally).
// Eigenvalues are computed in a separate pass only when asked for (they are needed for CSV
// output and figures).
#pragma once

#include <array>
#include <complex>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vergence/control/point_status.h"
#include "vergence/control/reduction.h"
#include "vergence/geometry/rig.h"
#include "vergence/stability/discrete.h"
#include "vergence/stability/map_tally.h"
#include "vergence/stability/planar.h"
#include "vergence/util/grid.h"

namespace vergence::stability {

struct MapOptions {
  int threads = 0;           // 0: all hardware threads
  bool eigenvalues = false;  // also compute the eigenvalues of M at every valid point
  // A progress line over the points on a terminal (util/progress.h; the eigenvalue pass
  // when asked, being the long one, else the stability pass).
  bool progress = false;
  // P control with a whole-sample delay (CoefficientTestCovers): also classify every valid
  // point under this sampled model in the stability pass, without eigenvalues
  // (sampled_kernel.h), into StabilityMap::sampled_stable.
  const SampledOptions* sampled_stability = nullptr;
  // Visibility (StabilityMap::visible): whether the true cameras see each point, their pixel
  // at least image_margin_px (px, >= 0) inside the image. Off in the probability draws.
  bool visibility = true;
  double image_margin_px = 0;

  void Check() const;  // throws InputError
};

// How StabilityMap::visible was decided.
enum class VisibilityTest : uint8_t {
  kNone,             // not computed (visible is empty)
  kInFront,          // no camera has an image size (the planar problem, normalised rigs):
                     // visible = strictly in front of both true cameras
  kImage,            // both true cameras have an image size: in front and inside the image
                     // less the margin
  kImageWhereKnown,  // one camera has an image size: the image test there, in front for the other
};
// "none", "in_front", "image", "image_where_known".
const char* ToString(VisibilityTest test);

// Throws InputError unless the margin is finite, >= 0 and less than half the smaller side of
// every image of the rig whose size is known.
void CheckImageMargin(const geometry::Rig& rig, double margin_px);

struct StabilityMap {
  GridAxis x, y, z;
  int dim = 2;                  // 2: planar problem, 3: stereo rig
  std::vector<uint8_t> valid;   // M defined at the point (reason == kOk)
  std::vector<uint8_t> stable;  // every eigenvalue of M has a positive real part
  // Why M is (not) defined: a control::PointStatus per point, from the same checks that set
  // valid (valid[i] == (reason[i] == kOk)).
  std::vector<uint8_t> reason;
  // Seen by both true cameras (MapOptions::visibility; empty when not computed).
  std::vector<uint8_t> visible;
  VisibilityTest visibility = VisibilityTest::kNone;
  double image_margin_px = 0;
  std::vector<std::complex<double>> eig;  // dim per point (sorted by real part), if asked
  double compute_seconds = 0;             // stability pass only
  int threads_used = 1;

  // Sampled-time model (ApplySampledModel), per point; empty when not applied.
  std::vector<uint8_t> disc_stable;
  std::vector<uint8_t> damping;          // Damping as an integer
  std::vector<double> max_root_modulus;  // NaN where not valid
  double sampled_seconds = 0;
  SampledOptions sampled;
  bool HasSampled() const { return !disc_stable.empty(); }
  // The sampled model's stability flag alone, from the coefficient test
  // (MapOptions::sampled_stability, for the loop sampled_stability_loop), 0 where not valid;
  // empty when not asked.
  std::vector<uint8_t> sampled_stable;
  SampledOptions sampled_stability_loop;
  // ApplySampledModel on a map with sampled_stable (for the same loop) takes disc_stable from
  // the coefficient test and counts here the valid points where the eigenvalues' verdict
  // differs (max |root| < 1 on the computed roots); -1: the verdict is the eigenvalues'.
  int64_t sampled_disagreements = -1;
  bool SampledFromCoefficients() const { return sampled_disagreements >= 0; }

  int64_t Points() const { return static_cast<int64_t>(x.n) * y.n * z.n; }
  int64_t Index(int ix, int iy, int iz) const {
    return (static_cast<int64_t>(iz) * y.n + iy) * x.n + ix;
  }
  void Position(int64_t idx, double* px, double* py, double* pz) const;
  // The counts of valid, stable, reason and visible as the stability pass took them, row by
  // row (PlanarMap, RigMap); empty for a map assembled otherwise. The counting functions below
  // answer from it when present, else count the flags: code that changes those flags after
  // the map was computed must reset it.
  std::optional<MapTally> tally;

  int64_t ValidPoints() const;
  int64_t StablePoints() const;
  bool HasVisibility() const { return !visible.empty(); }
  int64_t VisiblePoints() const;
  int64_t ValidVisiblePoints() const;   // VisibleAnd(valid)
  int64_t StableVisiblePoints() const;  // VisibleAnd(stable)
  // Points whose flag (stable, valid, sampled_stable, disc_stable: one per point) is set and
  // that are visible.
  int64_t VisibleAnd(const std::vector<uint8_t>& flag) const;
  // Points per reason (index: control::PointStatus).
  std::array<int64_t, control::kPointStatusCount> ReasonCounts() const;
  double PointsPerSecond() const { return compute_seconds > 0 ? Points() / compute_seconds : 0.0; }
  // Smallest real part of the eigenvalues at a point (NaN when invalid or not computed).
  double MinRealEigenvalue(int64_t idx) const;
};

// The planar problem on an x–z grid (y = 0).
StabilityMap PlanarMap(const PlanarProblem& problem, const GridAxis& x, const GridAxis& z,
                       const MapOptions& options = {});

// A stereo rig: `truth` makes the measurements, `estimate` is the controller's
// calibration (both must hold exactly two posed cameras).
StabilityMap RigMap(const geometry::Rig& truth, const geometry::Rig& estimate,
                    control::Reduction projection, const GridAxis& x, const GridAxis& y,
                    const GridAxis& z, const MapOptions& options = {});

// A map problem: the planar model or a stereo rig, with its grid.
struct MapProblem {
  bool planar = true;
  PlanarProblem planar_problem;
  geometry::Rig truth, estimate;  // two posed cameras each (rig problems)
  control::Reduction projection = control::Reduction::kDrop4;
  GridAxis x, y{0, 0, 1}, z;
};

StabilityMap ComputeMap(const MapProblem& problem, const MapOptions& options = {});

// The map at arbitrary points (not a grid): one x sample per point (x = 0 .. N-1, y and z a
// single sample), the same criteria as the grid maps (closed form; the eigenvalues when
// options.eigenvalues). Planar problems need y = 0 at every point. Throws InputError for no
// points, or a non-finite coordinate or y != 0 on a planar problem.
StabilityMap PointsMap(const MapProblem& problem, const std::vector<Eigen::Vector3d>& points,
                       const MapOptions& options = {});

// Eigenvalues of M at one point, sorted by real part (2 for planar problems, 3 for
// rigs; *dim says which). Returns false where M is undefined.
bool PointEigenvalues(const MapProblem& problem, double x, double y, double z,
                      std::array<std::complex<double>, 3>* eig, int* dim);

// Classifies every valid point of a map that holds eigenvalues under the sampled
// model (fills disc_stable, damping, max_root_modulus, sampled_seconds). The root modulus and
// the damping come from the eigenvalues; the verdict (disc_stable) from the coefficient test
// when the map holds it for this loop (sampled_stable; the damping is then "unstable" exactly
// where the verdict is), else from the roots. Throws (a programming error) when sampled_stable
// was computed for another loop.
void ApplySampledModel(StabilityMap* map, const SampledOptions& options, int threads = 0);

// A map under the sampled model, the one entry for maps, validation and figures: the
// eigenvalues (for the root moduli and the damping) and, where CoefficientTestCovers(loop), the
// verdict of the eigenvalue-free coefficient test, checked point by point against the
// eigenvalues' (StabilityMap::sampled_disagreements). `options.eigenvalues` and
// `options.sampled_stability` are set here.
StabilityMap ComputeSampledMap(const MapProblem& problem, MapOptions options,
                               const SampledOptions& loop);
// The same at arbitrary points (PointsMap).
StabilityMap ComputeSampledPoints(const MapProblem& problem,
                                  const std::vector<Eigen::Vector3d>& points, MapOptions options,
                                  const SampledOptions& loop);

// Per-point gain limits k_max, k_osc (NaN where not valid) from the eigenvalues.
void ComputeGainMaps(const StabilityMap& map, const SampledOptions& options,
                     std::vector<double>* k_max, std::vector<double>* k_osc, int threads = 0,
                     const GainBoundsOptions& bounds = {});

}  // namespace vergence::stability
