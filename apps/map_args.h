// The geometry flags shared by the map commands (stability-map, gain-bounds): the
// planar problem or a stereo rig with a plane or volume grid, and the sampled model.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "vergence/report/map_output.h"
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
  // stability probability from a calibration covariance
  std::string covariance;
  int samples = 200;
  uint64_t seed = 1;
  // sampled model
  std::string model = "continuous";
  double period = 0.063, gain = 1.0, integral_gain = 0.0;
  int delay = -1;        // -1: not given (1 sample, or from --latency)
  double latency = NAN;  // --latency: total latency (s), fractional samples allowed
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
void AddRigFlags(CLI::App* app, MapArgs* a);
// --covariance, --samples, --seed (probability of stability).
void AddCovarianceFlags(CLI::App* app, MapArgs* a);
// --model continuous|sampled (with_model), --period, --delay, --gain (with_gain),
// --integral-gain.
void AddSampledFlags(CLI::App* app, MapArgs* a, bool with_model, bool with_gain);

// Validates the flags and builds the problem (throws InputError). `grid_required`:
// the axes must be given (gain-bounds --point does without).
ResolvedMap ResolvePlanar(const MapArgs& a, bool grid_required = true);
ResolvedMap ResolveRig(const MapArgs& a, bool grid_required = true);

// The sampled options from the flags (validated).
stability::SampledOptions SampledFrom(const MapArgs& a);

// Help text for the planar and rig subcommands.
extern const char* const kPlanarHelp;
extern const char* const kRigHelp;

}  // namespace vergence::cli
