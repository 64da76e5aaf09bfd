// stable_fraction RIG.json [PERTURBATION]: the fraction of an x-z plane (y = 0, x in
// -0.5..0.5 m, z in 0.5..3 m, 101 x 101 points) where the loop that uses RIG's calibration
// is stable when the true cameras are RIG perturbed by PERTURBATION (default inward=2),
// with the default reduction (drop4). Exit 2 with the library's message for bad input.
#include <cstdio>
#include <exception>
#include <string>

#include "vergence/geometry/perturb.h"
#include "vergence/io/rig_json.h"
#include "vergence/stability/map.h"
#include "vergence/util/error.h"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: stable_fraction RIG.json [PERTURBATION]\n");
    return 2;
  }
  try {
    const vergence::geometry::Rig estimate = vergence::io::ReadVergenceRig(argv[1]).rig;
    const vergence::geometry::Rig truth =
        vergence::geometry::ApplyPerturbation(estimate, argc > 2 ? argv[2] : "inward=2");
    const vergence::stability::StabilityMap map =
        vergence::stability::RigMap(truth, estimate, vergence::control::Reduction::kDrop4,
                                    {-0.5, 0.5, 101}, {0, 0, 1}, {0.5, 3.0, 101});
    std::printf("points %lld valid %lld stable %lld stable_fraction %.6f\n",
                static_cast<long long>(map.Points()), static_cast<long long>(map.ValidPoints()),
                static_cast<long long>(map.StablePoints()),
                static_cast<double>(map.StablePoints()) / static_cast<double>(map.Points()));
    return 0;
  } catch (const vergence::InputError& e) {
    std::fprintf(stderr, "stable_fraction: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stable_fraction: internal error: %s\n", e.what());
    return 1;
  }
}
