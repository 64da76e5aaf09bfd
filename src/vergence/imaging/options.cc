#include "vergence/imaging/options.h"

#include <cmath>
#include <string>

#include "vergence/util/error.h"

namespace vergence::imaging {

void Imaging::Check() const {
  Require(std::isfinite(gain) && gain >= 0, "expected a finite gain >= 0", "", 0, "gain");
  Require(std::isfinite(brightness), "expected a finite brightness", "", 0, "brightness");
  Require(std::isfinite(blur_sigma_px) && blur_sigma_px >= 0 && blur_sigma_px <= 50,
          "expected a blur sigma in 0..50 px", "", 0, "blur_sigma_px");
  Require(std::isfinite(noise_sigma_dn) && noise_sigma_dn >= 0,
          "expected a finite noise sigma >= 0", "", 0, "noise_sigma_dn");
  Require(supersample >= 1 && supersample <= 16,
          "expected a supersample factor in 1..16, got " + std::to_string(supersample), "", 0,
          "supersample");
}

void TrackerOptions::Check() const {
  Require(segment_px >= 3 && segment_px <= 500, "expected a segment length in 3..500 px", "", 0,
          "segment_px");
  Require(search_px >= 1 && search_px <= 500, "expected a search range in 1..500 px", "", 0,
          "search_px");
  Require(std::isfinite(min_contrast_dn) && min_contrast_dn >= 0, "expected a finite contrast >= 0",
          "", 0, "min_contrast_dn");
  Require(min_edge_points >= 2 && min_edge_points <= segment_px,
          "expected 2..segment_px (" + std::to_string(segment_px) + ") edge points", "", 0,
          "min_edge_points");
}

}  // namespace vergence::imaging
