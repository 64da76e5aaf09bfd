// `vergence reproduce`: regenerates the paper-reproduction report (README.md and
// figures) by running the analyses. Nothing in the report is typed in by hand: every
// number and figure comes from this run.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace vergence::paper {

struct PaperReportOptions {
  std::string out_dir = "reports/paper";
  std::string data_dir = "data";  // data/rigs/paper.json: the paper-like rig
  // reports/calibration.md (OpenCV comparison, real recording); empty: the folder above
  // out_dir.
  std::string calibration_md;
  // The vergence binary, for the manifest's batch runs (the app passes /proc/self/exe).
  std::string executable;
  // The command line as a function (batch::BatchOptions::entry): the manifest's runs are
  // forked copies of this process instead of new ones. Empty: exec `executable`.
  std::function<int(const std::vector<std::string>&)> entry;
  int threads = 0;
  bool progress = false;  // a progress line over the sections, on a terminal only
  void Check() const;
};

struct PaperReportSummary {
  int claims = 0;  // the paper's claims (the claims table)
  int claims_holding = 0;
  int checks = 0;  // the toolkit's own checks (not the paper's claims)
  int checks_holding = 0;
  double seconds = 0;
};

PaperReportSummary WritePaperReport(const PaperReportOptions& options);

}  // namespace vergence::paper
