#include "vergence/stability/map_tally.h"

namespace vergence::stability {

void MapTally::Add(const MapTally& o) {
  for (int k = 0; k < control::kPointStatusCount; ++k) reasons[k] += o.reasons[k];
  stable += o.stable;
  visible += o.visible;
  valid_visible += o.valid_visible;
  stable_visible += o.stable_visible;
}

void TallyRow(const uint8_t* reason, const uint8_t* stable, const uint8_t* visible, int count,
              MapTally* tally) {
  static_assert(control::kPointStatusCount == 5, "one sum per status below");
  // Sums of bytes compared with constants: loops that vectorise. 32 bits hold a row's counts.
  int ok = 0, behind = 0, triangulation = 0, focal = 0, interaction = 0, st = 0;
#pragma omp simd reduction(+ : ok, behind, triangulation, focal, interaction, st)
  for (int k = 0; k < count; ++k) {
    const int why = reason[k];
    ok += why == 0;
    behind += why == 1;
    triangulation += why == 2;
    focal += why == 3;
    interaction += why == 4;
    st += stable[k];
  }
  int64_t* r = tally->reasons;
  r[0] += ok;
  r[1] += behind;
  r[2] += triangulation;
  r[3] += focal;
  r[4] += interaction;
  tally->stable += st;
  if (!visible) return;
  int vis = 0, vis_valid = 0, vis_stable = 0;
#pragma omp simd reduction(+ : vis, vis_valid, vis_stable)
  for (int k = 0; k < count; ++k) {
    const int v = visible[k];
    vis += v;
    vis_valid += v & (reason[k] == 0);
    vis_stable += v & stable[k];
  }
  tally->visible += vis;
  tally->valid_visible += vis_valid;
  tally->stable_visible += vis_stable;
}

}  // namespace vergence::stability
