// vergence reproduce: regenerate reports/paper/ from the code.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "vergence/paper/index_page.h"
#include "vergence/paper/paper_report.h"

namespace vergence::cli {

void RegisterReproduce(CLI::App* app) {
  auto o = std::make_shared<paper::PaperReportOptions>();
  CLI::App* cmd = app->add_subcommand(
      "reproduce",
      "Rerun the paper's analyses and rewrite the report folder (README.md, claims.json, "
      "figures and index.html, the report as one interactive page).");
  cmd->add_option("--out", o->out_dir, "output folder (default reports/paper)");
  cmd->add_option("--threads", o->threads, "worker threads (0 = all cores)");
  auto index_only = std::make_shared<bool>(false);
  cmd->add_flag("--index-only", *index_only,
                "only rewrite the folder's index.html (the report as one interactive page) from "
                "its README.md, claims.json, figures/ and PNGs, running nothing");
  auto quiet = std::make_shared<bool>(false);
  AddQuietFlag(cmd, quiet.get());
  cmd->callback([o, quiet, index_only] {
    if (*index_only) {
      std::printf("reproduce: %s\n", paper::WritePaperIndex(o->out_dir).c_str());
      return;
    }
    o->progress = !*quiet;
    std::error_code ec;
    o->executable = std::filesystem::read_symlink("/proc/self/exe", ec).string();
    o->entry = RunCommandLine;
    const paper::PaperReportSummary s = paper::WritePaperReport(*o);
    std::printf(
        "reproduce: %d of %d paper claims hold; %d of %d toolkit checks hold; report in "
        "%s/README.md (%.1f s)\n",
        s.claims_holding, s.claims, s.checks_holding, s.checks, o->out_dir.c_str(), s.seconds);
  });
}

}  // namespace vergence::cli
