// Certified stability maps: proofs over grid cells instead of samples (docs/method.md,
// "Certified stability").
//
// A grid cell is the box around a sample: along an axis with n > 1 samples, cell i spans
// from the midpoint with sample i − 1 to the midpoint with sample i + 1 (half a step beyond
// the first and last samples), so the cells tile the grid's extent; along an axis with one
// sample (the fixed coordinate of a plane) the cell is that value. The cell's label is a
// proof about every point of the box, in exact real arithmetic, from outward-rounded
// interval bounds (interval.h):
//   proved_stable    M is defined at every point and every eigenvalue has a positive real
//                    part (continuous), or every root of the sampled loop is strictly inside
//                    the unit circle (sampled);
//   proved_unstable  M is defined at every point and the criterion fails at every point;
//   invalid          every point lies behind (or in the focal plane of) a true camera;
//   undecided        none of these could be proved (a bound straddles zero, a division by an
//                    interval containing 0, a cell touching a singular point).
// An undecided cell is split in halves along its widest side, recursively, while that side
// exceeds the minimum cell size; the grid cell keeps a label only when every piece has it,
// and the measures (area, volume) of the pieces proved in each class are summed over the
// map. Before a piece's bounds are evaluated its corners are classified in plain floating
// point (Certifier::PointGuess); a piece whose corners are guessed differently is split
// without the evaluation (the guess never labels anything).
//
// The bounds avoid the divisions of the float kernels: with row scalings by the (positive)
// depths, the closed loop of a drop-row reduction (and of the planar problem) is
//   M = Ĵ⁻¹J = G / μ,  G = adj(Ĥ) diag(w) J̃,  μ = δ det Ĥ D₁² D₂²,
// with J̃ the true Jacobian rows times D_i², δ = det of the depth-scaled triangulation rows
// (r̂ = ρ / δ), Ẽ_i = δ × the estimated depth of r̂, Ĥ the controller's rows times Ẽ_i² / δ,
// w_j = Ẽ_i² D_ī² (ī the other camera): polynomials in the point. Continuous stability is
// Routh–Hurwitz on s·G, s = sign(δ det Ĥ) (2×2: s tr G > 0 and det Ĥ det J̃ > 0; 3×3:
// s tr G > 0, s det J̃ > 0, s (tr G c₂(G) − det G) > 0). The sampled loop uses the
// invariants of M with the factors common to G and μ cancelled (tr G / μ, c₂ and det M over
// μ ν, ν = δ D₁² D₂², certify.cc's Bounds), divided about their centres' quotient, as affine
// forms (planar) or second-order Taylor models turned into affine forms afterwards (rigs;
// interval.h's Taylor2). Tried in turn: the constant coefficient |p(0)| = |aⁿ det M| >= 1, compared
// without a division (proves instability where M is unbounded near μ = 0); the Schur–Cohn
// recursion on the box's coefficients (a step whose reflection coefficient is proved inside
// (−1, 1) continues, one proved outside proves instability, any other leaves it to the
// next test); the recursion at the box's centre together with a proof that no root lies on
// the unit circle for any coefficients of the box (arcs of the circle against the affine
// coefficients), which carries the centre's verdict to the whole box.
// The inputs are exact as given: the planar problem's angles (cos and sin enclosed), a rig's
// projection rows and centres as the doubles of geometry::MakeViews.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vergence/geometry/rig_parameter.h"
#include "vergence/stability/discrete.h"
#include "vergence/stability/interval.h"
#include "vergence/stability/map.h"

namespace vergence::stability {

enum class CellLabel : uint8_t { kUndecided = 0, kProvedStable, kProvedUnstable, kInvalid };
inline constexpr int kCellLabelCount = 4;
// "undecided", "proved_stable", "proved_unstable", "invalid".
const char* ToString(CellLabel label);

struct CertifyOptions {
  // Undecided boxes are halved while their widest side is longer than this (m; 0: no
  // subdivision, one box per grid cell).
  double min_cell = 0;
  // The sampled loop (P control, whole-sample delay) instead of continuous time.
  bool sampled = false;
  SampledOptions sampled_options;
  int threads = 0;  // 0: all hardware threads
  bool progress = false;
  // Before a box's interval evaluation, classify its corners in plain floating point
  // (Certifier::PointGuess): a box whose corners are guessed differently is split (or, at the
  // minimum cell, left undecided) without the evaluation. The guess only ever skips an attempt
  // at a proof, so labels stay proofs; false evaluates every box (for tests).
  bool corner_pretest = true;
  // Sampled rig maps: restrict a box's second-order models to its pieces (Certifier::PieceModel)
  // and try them before evaluating a piece afresh. Only ever adds a proof; false evaluates
  // every piece afresh (for tests).
  bool piece_models = true;
  void Check() const;  // throws InputError
};

// The bound of a whole box of set points for one problem: construct once, evaluate many.
// Planar problems ignore y. Rig problems need a drop-row reduction (drop1..drop4).
class Certifier {
 public:
  // What one caller's boxes pass on to the next (optional; one per thread): the partition of
  // the unit circle's arcs that the last sampled circle test excluded 0 on, where the next
  // descent starts (a neighbouring box needs nearly the same partition, so the descent from
  // the whole arcs repeats the failures of the coarser arcs). Any partition into arcs of
  // CircleArcs' trees covers the circle, so the hint changes the cost, not the proof.
  // Labels depend on it only where an arc's exclusion fails and its halves' succeed (or the
  // reverse): clear it at the start of each grid cell for labels that do not depend on the
  // order of the cells.
  struct Scratch {
    std::vector<int> frontier, next, stack;  // arcs as s * (nodes of a tree) + node
    void Clear() { frontier.clear(); }
  };
  Certifier(const MapProblem& problem, const CertifyOptions& options);
  CellLabel Box(const Interval& x, const Interval& y, const Interval& z,
                Scratch* scratch = nullptr) const;

  // Sampled rig maps: a box's polynomials of the loop (the depths, δ, det Ĥ and the
  // invariants' numerators and denominators, certify.cc) as second-order models over the box,
  // which CertifyMap restricts to the box's pieces as it halves them (interval.h's Restrict:
  // exact but for rounding) instead of evaluating the rig's arithmetic again for each piece.
  // A restricted model encloses the polynomials over the piece, so a label from it is a
  // proof; it is only wider than the piece's own models (its remainder is the box's), so
  // CertifyMap evaluates a piece afresh where its restricted model leaves it undecided.
  struct PieceModel;  // certify.cc
  bool HasPieceModels() const { return !planar_ && options_.sampled && options_.piece_models; }
  void ModelOf(const Interval& x, const Interval& y, const Interval& z, PieceModel* out) const;
  // The label from a model: `fresh` for a box's own model (then the same label as Box for a box
  // above the minimum cell), else for a restricted one (its invariants as affine forms).
  CellLabel FromModel(const PieceModel& m, bool fresh, Scratch* scratch = nullptr) const;

  // The point's class guessed in round-to-nearest doubles by the same formulas as Box (the
  // true rig's geometry, the criterion at the point): no proof, and wrong where rounding
  // matters (near a boundary or a singular point). CertifyMap uses it only to skip the
  // interval evaluation of boxes that it guesses straddle a boundary.
  // kStable and kUnstable come with the signs of δ and det Ĥ (certify.cc's Bounds) as bits:
  // corners on two sides of a surface where one of them is 0 (M undefined, no box holding it
  // is provable) are guessed differently.
  enum class Guess : uint8_t {
    kUndefined = 0,
    kStable,
    kUnstable,
    kBehind,
    kNegativeDelta = 4,  // a bit: δ < 0
    kNegativeSign = 8,   // a bit: δ det Ĥ < 0
  };
  Guess PointGuess(double x, double y, double z) const;

  // The planar problem with interval calibrations (certified margins): the true cameras'
  // angles and baseline may be intervals; the estimate is the problem's.
  struct PlanarIntervalCalibration {
    Interval baseline, theta1, theta2;
  };
  CellLabel PlanarBox(const PlanarIntervalCalibration& truth, const Interval& x,
                      const Interval& z) const;

  // Rig problems, certified margins: the true rig is the estimate changed by `parameters`
  // applied in order as geometry::Apply does (yaw, pitch, roll about the camera's own axes,
  // x, y, z along them, cx, cy, cz in W), each with its SI value anywhere in `values` (the
  // parameters' own `value` is ignored). At most 12 parameters; other kinds throw InputError
  // (SupportsRigParameters).
  CellLabel RigTruthBox(const std::vector<geometry::RigParameter>& parameters,
                        const std::vector<Interval>& values, const Interval& x, const Interval& y,
                        const Interval& z) const;
  // Whether RigTruthBox takes these parameters; the message says why not.
  static bool SupportsRigParameters(const std::vector<geometry::RigParameter>& parameters,
                                    std::string* why);

  // The planar camera frames as intervals (cos and sin of the angles enclosed).
  struct Frames2 {
    Interval cx[2], ax[2], az[2], bx[2], bz[2];
  };
  // The sampled loop's w = z^d (z − 1) and its powers w^k (k = 1, 2, 3) over an arc
  // θ = θm + h s, s ∈ [−1, 1], of the unit circle, for the test that no root lies on it, in a
  // first-order form in s: w^k ∈ (re[k−1] + s d_re[k−1] ± rem[k−1]) + i (im + s d_im ± rem),
  // re, im the value at θm, d_re, d_im h times the derivative there, rem the second-order
  // remainder's bound.
  struct ArcPowers {
    Interval re[3], im[3], d_re[3], d_im[3];
    double rem[3];
    // The same as affine forms in s, form[0][k − 1] for the real part of w^k and form[1] for
    // the imaginary part: {c, g, e} for c + g s + [−e, e].
    double form[2][3][3];
  };

 private:
  static Frames2 FramesOf(const PlanarIntervalCalibration& c);
  CellLabel Planar(const Frames2& t, const Interval& x, const Interval& z, Scratch* scratch) const;
  CellLabel Rig(const Interval& x, const Interval& y, const Interval& z, Scratch* scratch) const;
  // RigTruthBox in affine forms over N >= 3 + parameters.size() symbols.
  template <int N>
  CellLabel RigTruthBoxIn(const std::vector<geometry::RigParameter>& parameters,
                          const std::vector<Interval>& values, const Interval& x, const Interval& y,
                          const Interval& z) const;

  bool planar_;
  CertifyOptions options_;
  Frames2 truth2_, est2_;
  int drop_ = 3;
  double tP_[2][9], tc_[2][3], eP_[2][9], ec_[2][3];
  double est_R_[2][9], est_c_[2][3], k_map_[2][9];  // the estimate's cameras, K̂⁻¹K̂
  std::vector<ArcPowers> arcs_;                     // sampled: the circle test's arcs
};

// The circle test's arcs (Certifier::ArcPowers) for M of size dim and the loop's delay:
// kCircleArcStart arcs of θ ∈ [0, π] (arc s spans [sπ, (s + 1)π] / kCircleArcStart), each
// a complete binary tree of halvings kCircleArcDepth deep in heap order (node j's halves are
// 2j + 1 and 2j + 2), tree after tree. Node [lo, hi] has θm = the double 0.5 lo + 0.5 hi and
// h >= the distance from θm to either end.
inline constexpr int kCircleArcStart = 8, kCircleArcDepth = 8;
std::vector<Certifier::ArcPowers> CircleArcs(int dim, int delay);

// Whether a problem can be certified (planar, or a rig with a drop-row reduction); the
// message says why not.
bool CanCertify(const MapProblem& problem, std::string* why);

// The bounds of cell i of an axis (see above).
Interval CellBounds(const GridAxis& axis, int i);

struct CertifiedMap {
  GridAxis x, y, z;
  int measure_dim = 0;         // axes with more than one sample (2: area m², 3: volume m³)
  std::vector<uint8_t> label;  // a CellLabel per grid cell, in the map's order
  std::array<int64_t, kCellLabelCount> cells{};   // grid cells per label
  std::array<double, kCellLabelCount> measure{};  // proved pieces per class (undecided: rest)
  double total_measure = 0;                       // of all cells
  int64_t boxes = 0;                              // boxes (pieces) labelled
  int64_t boxes_skipped = 0;  // of those, left undecided by the corner pre-test unevaluated
  int max_depth = 0;          // deepest subdivision (halvings of one side each)
  double finest_cell = 0;     // widest side of the smallest piece (m)
  CertifyOptions options;
  double seconds = 0;
  int threads_used = 1;
};

// Labels every cell of the problem's grid. Throws InputError when the problem cannot be
// certified (CanCertify) or the options are bad.
CertifiedMap CertifyMap(const MapProblem& problem, const CertifyOptions& options);

}  // namespace vergence::stability
