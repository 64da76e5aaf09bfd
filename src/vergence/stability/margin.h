// Worst-case calibration margins: how much calibration error a region of set points
// can take before some point loses stability.
//
// A perturbation family names the calibration parameters that may err and their
// scales; a perturbation is a vector p of scaled values, the true calibration is the
// estimate changed by (scale_j p_j), and its size is the Euclidean norm |p|.
// Per point the margin is
//   continuous  min Re eig(W), W = T⁻¹S ~ M⁻¹ (= 1 at exact calibration; it crosses 0
//               continuously where r̂ runs off to infinity, unlike eig M);
//   sampled     1 - (largest root modulus of the sampled loop), clipped to [-1, 1];
// -1 where the point is not seen. A region's margin is the minimum over its points.
// Largest radius: bisection on ρ of "the worst perturbation on the sphere |p| = ρ keeps
// every point stable" (this assumes the unstable set grows with ρ, as it does for the
// families here); the worst case on a sphere comes from an NLopt global search
// (DIRECT-L by default; ISRES, CRS2 or MLSL) over u ∈ [-1, 1]^m with p = ρ u/|u|,
// polished by BOBYQA. One-parameter families evaluate both ends of the sphere exactly.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vergence/geometry/rig_parameter.h"
#include "vergence/stability/discrete.h"
#include "vergence/stability/map.h"

namespace vergence::stability {

// The planar problem's parameters (it has no rig): inward (θ1 += a, θ2 -= a), θ1, θ2 in
// degrees, the baseline in metres.
enum class PlanarParameter { kInward, kTheta1, kTheta2, kBaseline };

struct PerturbationFamily {
  std::string spec;
  std::vector<std::string> names;  // "inward", "theta1", "CAM.yaw", ...
  std::vector<double> scales;      // physical units per scaled unit (deg, m, factor)
  std::vector<std::string> units;  // "deg", "m", "factor"
  bool one_sided = false;          // "inward+": only p >= 0 (one-parameter families)
  // Rigs: the typed parameter of each name (values set by ApplyFamily).
  std::vector<geometry::RigParameter> parameters;
  // Planar: the parameter of each name.
  std::vector<PlanarParameter> planar;
  int Dim() const { return static_cast<int>(names.size()); }
};

// Families: "inward[=S]" (both cameras toward each other, S deg per unit, default 1;
// the sphere |p| = ρ is {+ρ, -ρ}, so outward rotation counts too), "inward+[=S]" (inward
// only: the sphere is {+ρ});
// rigs: "rot=Sdeg,trans=S" (yaw, pitch, roll of each camera in S degrees and x, y, z in
// S metres; either part may be left out), "f=S" (focal factor S per unit), or explicit
// "CAM.PARAM=S,...". Planar: "inward[=S]", "theta=S" (θ1 and θ2 independently),
// "theta1=S", "theta2=S", "baseline=S" (metres). Throws InputError.
PerturbationFamily ParseFamily(const std::string& spec, const MapProblem& problem);

// The problem whose truth is the estimate changed by the scaled perturbation p.
MapProblem ApplyFamily(const PerturbationFamily& family, const std::vector<double>& p,
                       const MapProblem& base);

struct Region {
  std::vector<Eigen::Vector3d> points;
  std::string description;
  // A "box:" region also keeps its extent: a certified margin (CertifyMargin) is a proof
  // for every point of the box, not only its samples (axes of one value: that value).
  bool is_box = false;
  Eigen::Vector3d box_lo = Eigen::Vector3d::Zero(), box_hi = Eigen::Vector3d::Zero();
};

// "box:x=A:B[:N],y=C:D[:N],z=E:F[:N]" (also without "box:"; each axis sampled with N or
// `samples` points), "point:x,y,z", "disc:CX,CZ,R" (planar x–z disc, a samples×samples
// grid clipped to the disc), "points:FILE.csv" (header with x,y,z; planar files may
// give x,z). Planar regions must have y = 0. Throws InputError.
// "points:FILE" regions are read by `read_points` (the CLI passes io::ReadPointsCsv:
// reading files belongs to io/).
using PointsReader = std::function<std::vector<Eigen::Vector3d>(const std::string&, bool)>;
Region ParseRegion(const std::string& spec, int samples, bool planar,
                   const PointsReader& read_points = nullptr);

enum class MarginModel { kContinuous, kSampled };

// The global optimisers a margin search can use: "direct", "isres", "crs", "mlsl".
std::vector<std::string> MarginAlgorithms();

struct MarginOptions {
  MarginModel model = MarginModel::kContinuous;
  SampledOptions sampled;
  std::string algorithm = "direct";  // one of MarginAlgorithms()
  int global_evaluations = 600;      // per sphere search
  int local_evaluations = 200;       // BOBYQA polish
  double radius_tolerance = 1e-5;    // relative, bisection on the radius
  double max_radius = 1000;          // search limit (scaled units)
  double initial_radius = 0.25;      // bracketing starts here and grows by 1.5 per step
  uint64_t seed = 1;                 // stochastic algorithms
  // A progress line on a terminal (util/progress.h): LargestStableRadius counts the radii
  // searched (the total an estimate of the bracketing and bisection steps, refined as they
  // go), WorstCaseAtRadius the evaluations (of the search's budget).
  bool progress = false;
  void Check() const;  // throws InputError
};

struct WorstCase {
  double radius = 0;
  std::vector<double> p;         // scaled perturbation
  double margin = 0;             // region margin under p (< 0: some point unstable)
  double unstable_fraction = 0;  // of region points, under p
  int64_t evaluations = 0;
};

struct MarginResult {
  double nominal_margin = 0;  // region margin at exact calibration
  double largest_radius = 0;  // every |p| <= this keeps the region stable
  bool unbounded = false;     // stable up to max_radius
  WorstCase worst;            // the destabilising perturbation just beyond the radius
  int64_t evaluations = 0;
  int bisection_steps = 0;
  double seconds = 0;
  std::string message;
};

// Region margin (minimum over points) of one calibration and the unstable count.
double RegionMargin(const MapProblem& problem, const Region& region, const MarginOptions& o,
                    int64_t* unstable_points = nullptr);

// The margin of every region point (in the region's order) under one calibration; RegionMargin
// is their minimum.
std::vector<double> PointMargins(const MapProblem& problem, const Region& region,
                                 const MarginOptions& o);

WorstCase WorstCaseAtRadius(const MapProblem& base, const Region& region,
                            const PerturbationFamily& family, double radius,
                            const MarginOptions& options);

MarginResult LargestStableRadius(const MapProblem& base, const Region& region,
                                 const PerturbationFamily& family, const MarginOptions& options);

// Certified margins (docs/method.md, "Certified stability"): a bracket [ρ_lo, ρ_hi] with
// ρ_lo proved (every perturbation of the family with |p| <= ρ_lo keeps every point of the
// region stable, in exact arithmetic: branch and bound over region × perturbation boxes
// with the interval bounds of certify.h) and ρ_hi attained (a perturbation of that size,
// found by LargestStableRadius, that breaks it). A box region is proved as a continuum;
// other regions at their points. Planar problems (families inward, inward+, theta, theta1,
// theta2, baseline) and rigs with a drop-row reduction (families of yaw, pitch, roll, x, y,
// z, cx, cy, cz: rot=..., trans=... or CAM.PARAM=...; the ball |p| <= ρ is covered by boxes,
// those outside it dropped); continuous, or sampled with P control and a whole-sample delay.
struct CertifiedMarginOptions {
  double relative_gap = 1e-3;   // bisection on ρ_lo stops at (hi − lo) <= this × hi
  int64_t max_boxes = 2000000;  // per radius tried: beyond it the radius counts as not proved
  void Check() const;           // throws InputError
};

struct CertifiedMargin {
  double rho_lo = 0;            // proved
  double rho_hi = 0;            // attained (a destabilising perturbation of this size)
  bool rho_hi_found = false;    // false: stable up to the search limit, ρ_hi = max_radius
  double gap = 0;               // ρ_hi − ρ_lo
  double relative_gap = 0;      // gap / ρ_hi
  std::vector<double> worst_p;  // the perturbation attaining ρ_hi
  MarginResult search;          // the search that found ρ_hi
  int64_t boxes = 0;            // boxes evaluated by every proof
  int proofs = 0;               // radii tried
  double seconds = 0;           // search and proofs
  double proof_seconds = 0;
  std::string message;
};

// Throws InputError for problems it cannot prove (other reductions or rig parameters, PI
// or a fractional delay).
CertifiedMargin CertifyMargin(const MapProblem& base, const Region& region,
                              const PerturbationFamily& family, const MarginOptions& options,
                              const CertifiedMarginOptions& certify = {});

// Whether every perturbation in the ball |p| <= radius keeps every point of the region stable,
// proved (false: not proved, which is not a proof of instability); adds the boxes evaluated.
bool ProveStableBall(const MapProblem& base, const Region& region, const PerturbationFamily& family,
                     double radius, const MarginOptions& options, int64_t max_boxes,
                     int64_t* boxes = nullptr);

}  // namespace vergence::stability
