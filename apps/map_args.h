// The geometry flags shared by the map commands (stability-map, gain-bounds): the
// planar problem or a stereo rig with a plane or volume grid, and the sampled model.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "vergence/identify/loop_timing.h"
#include "vergence/report/map_output.h"
#include "vergence/stability/certify.h"
#include "vergence/stability/discrete.h"
#include "vergence/stability/map.h"

namespace vergence::cli {

struct MapArgs {
  // planar
  double baseline = 0, est_baseline = 0;
  std::string theta, est_theta = "0,0";
  // rig
  std::string estimate, truth, perturb, cameras, projection = "drop4", plane;
  double at = NAN;
  bool volume = false;
  // grid
  std::string x, y, z;
  int threads = 0;
  double image_margin = 0;  // --image-margin (px): visibility (rig maps)
  // stability probability from a calibration covariance
  std::string covariance;
  int samples = 200;
  uint64_t seed = 1;
  // sampled model
  std::string model = "continuous";
  double period = 0.063, gain = 1.0, integral_gain = 0.0;
  int delay = -1;        // -1: not given (1 sample, or from --latency)
  double latency = NAN;  // --latency: total latency (s), fractional samples allowed
  std::string loop;      // --loop: the identified loop (vergence.loop/1) instead of the timing
  // certified map (stability-map --certify)
  bool certify = false;
  double certify_min_cell = NAN;  // NaN: 1/32 of the finest grid step (1/8 in a volume)
};

struct ResolvedMap {
  stability::MapProblem problem;
  report::MapFigureOptions figure;
  nlohmann::json inputs;
  std::string headline;
  bool volume = false;
};

// Adds the "planar" or "rig" subcommand of a map command with its geometry flags.
CLI::App* AddGeometrySubcommand(CLI::App* cmd, bool planar, MapArgs* a);

void AddPlanarFlags(CLI::App* app, MapArgs* a);
// --image-margin PX (rig maps: a point counts as visible when its pixel is at least PX inside
// both true images).
void AddImageMarginFlag(CLI::App* app, MapArgs* a);
// The map options of the flags (threads, image margin checked against the problem's true
// cameras).
stability::MapOptions MapOptionsFrom(const MapArgs& a, const stability::MapProblem& problem);
void AddRigFlags(CLI::App* app, MapArgs* a);
// --plane, --at, --volume, --x, --y, --z, --threads (part of AddRigFlags).
void AddGridFlags(CLI::App* app, MapArgs* a);
// --covariance, --samples, --seed (probability of stability).
void AddCovarianceFlags(CLI::App* app, MapArgs* a);
// --model continuous|sampled (with_model), --period, --delay, --latency, --loop (which
// excludes the three before it), --gain (with_gain), --integral-gain.
void AddSampledFlags(CLI::App* app, MapArgs* a, bool with_model, bool with_gain);

// Validates the flags and builds the problem (throws InputError). `grid_required`:
// the axes must be given (gain-bounds --point does without).
ResolvedMap ResolvePlanar(const MapArgs& a, bool grid_required = true);
ResolvedMap ResolveRig(const MapArgs& a, bool grid_required = true);
// The grid of a rig map (--plane/--at or --volume, the axes) into resolved->problem, and the
// figure's axes, title and cameras (those of resolved->problem.truth).
void ResolveRigGrid(const MapArgs& a, ResolvedMap* resolved);
// The "slice" of the map inputs: "volume" or {plane, at}.
nlohmann::json SliceJson(const MapArgs& a);
// Two cameras of a rig file (--cameras A,B of a larger rig).
geometry::Rig LoadStereo(const std::string& path, const std::string& cameras);

// --certify, --certify-min-cell (stability-map).
void AddCertifyFlags(CLI::App* app, MapArgs* a);
// The certification options of the flags for a resolved problem (validated; throws
// InputError naming the flag): the sampled loop when --model sampled, the minimum cell.
stability::CertifyOptions CertifyOptionsFrom(const MapArgs& a,
                                             const stability::MapProblem& problem);

// The sampled options from the flags (validated): the period and latency of --loop where given.
stability::SampledOptions SampledFrom(const MapArgs& a);

// The identified loop of --loop (`loop` empty: none) as the analyses' timing for gains
// `sampled` and a robot's limits `robot` (identify::TimingOfLoop).
struct LoopArg {
  identify::IdentifiedLoop loop;
  identify::LoopTiming timing;
};
LoopArg ReadLoopArg(const std::string& loop, const stability::SampledOptions& sampled,
                    const sim::RobotOptions& robot = {});
// Adds "loop" (identify::LoopUsedJson) to an output document when --loop was given.
void AddLoopJson(nlohmann::json* doc, const MapArgs& a, bool simulated,
                 const sim::RobotOptions& robot = {});

// Help text for the planar and rig subcommands.
extern const char* const kPlanarHelp;
extern const char* const kRigHelp;

}  // namespace vergence::cli
