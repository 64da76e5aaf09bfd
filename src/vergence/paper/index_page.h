// reports/paper/index.html: the paper report as one self-contained page (report/html_page.h).
// Its parts are read from the report folder `vergence reproduce` writes, so that the page is
// rebuilt from the folder alone (`vergence reproduce --index-only`):
// - README.md: the title (its first "# " line), the sections ("## " and "### " headings) and
//   the figures each shows, in order (its "![caption](FILE.png)" images), and the Markdown
//   files it links;
// - claims.json (`vergence.paper-claims/1`, ClaimsJson): the paper's claims and the toolkit's
//   own checks, shown as two sortable, filterable tables;
// - figures/STEM.json (`vergence.figure/1`, report/plot_json.h), where the job wrote a
//   figure's data: the figure drawn with Plotly (hover, zoom), heat maps decimated to at most
//   62 500 cells with the full-resolution PNG one click away; otherwise the PNG itself,
//   embedded as a data: URI.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vergence/paper/report_text.h"
#include "vergence/report/plot.h"

namespace vergence::paper {

// claims.json: {"format": "vergence.paper-claims/1", "claims": [{claim, paper_section,
// reproduced, holds}], "checks": [{check, result, holds}], "claims_holding", "checks_holding"}.
nlohmann::json ClaimsJson(const std::vector<Claim>& claims,
                          const std::vector<ToolkitCheck>& checks);

// Writes a figure of the report: `png` to DIR/FILE and its panels' data to
// DIR/figures/STEM.json (STEM: FILE without ".png"), both atomically.
void WriteFigure(const std::string& dir, const std::string& file, const std::vector<uint8_t>& png,
                 const std::vector<report::Plot>& panels);

// The page of the report folder `dir` (as above). Throws InputError naming the file when
// README.md or claims.json is missing or malformed, or a figure's file cannot be read.
std::string PaperIndexHtml(const std::string& dir);

// Writes DIR/index.html (PaperIndexHtml) atomically; returns its path.
std::string WritePaperIndex(const std::string& dir);

}  // namespace vergence::paper
