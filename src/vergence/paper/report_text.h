// Pieces the report sections share: the rows of its two summary tables and its sections.
#pragma once

#include <string>
#include <vector>

namespace vergence::paper {

// A statement the paper makes, where it makes it, and what this run finds.
struct Claim {
  std::string claim;
  std::string paper_section;  // the paper's section (its title) and figure or equation
  std::string reproduced;
  bool holds = false;
};

// A check of the toolkit itself, not a statement of the paper: the simulated loop against
// the sampled map, calibration against the simulator's truth, the batch manifest's
// expectations, a numeric margin against its closed form.
struct ToolkitCheck {
  std::string check, result;
  bool holds = false;
};

// The paper's Figure 7 statement, one row of the claims table: the sampled analysis
// (paper_report.cc) finds the rotation band, the simulated loop (servo_experiments.cc) runs
// its middle; the row names both.
inline constexpr const char* kFigure7Claim =
    "Cameras rotated about 10 deg inward after calibration: gain 1.0 oscillates, gain 0.5 is "
    "stable, precision at the set point unchanged";
inline constexpr const char* kFigure7Section = "Experiments: Calibration Sensitivity, Figure 7";

// One section of the report: its Markdown, the paper's claims it tests and the toolkit's own
// checks it runs.
struct Section {
  std::string markdown;
  std::vector<Claim> claims;
  std::vector<ToolkitCheck> checks;
};

}  // namespace vergence::paper
