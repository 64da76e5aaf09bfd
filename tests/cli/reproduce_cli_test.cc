// `vergence reproduce`: the whole paper report regenerated into a scratch folder from the
// repository's data/ (its run time is the report's last line: 37 s on 2 threads in the
// previous report, 130 s at a load of 9-13), and the structure of its two summary tables.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli_fixture.h"

namespace {

namespace fs = std::filesystem;

using vergence::testing::Quote;
using vergence::testing::Result;
using vergence::testing::Shell;
using vergence::testing::Slurp;

class ReproduceCli : public vergence::testing::CliTest {};

// The rows of a Markdown table that starts with `header`: its cells, trimmed.
std::vector<std::vector<std::string>> TableRows(const std::string& md, const std::string& header) {
  std::vector<std::vector<std::string>> out;
  const size_t head = md.find(header + "\n");
  if (head == std::string::npos) return out;
  std::stringstream in(md.substr(head));
  std::string line;
  std::getline(in, line);  // header
  std::getline(in, line);  // |---|
  while (std::getline(in, line) && line.rfind("| ", 0) == 0) {
    std::vector<std::string> cells;
    size_t from = 2;
    for (size_t bar; (bar = line.find(" |", from)) != std::string::npos; from = bar + 3) {
      cells.push_back(line.substr(from, bar - from));
    }
    out.push_back(std::move(cells));
  }
  return out;
}

// (text, verdict) of each row, the verdict "yes" or "no" from the last cell.
std::vector<std::pair<std::string, std::string>> Verdicts(
    const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& r : rows) {
    out.emplace_back(r.front(), r.back().find("no") != std::string::npos ? "no" : r.back());
  }
  return out;
}

const char kClaimsHeader[] = "| paper claim | paper section | reproduced | holds? |";
const char kChecksHeader[] = "| check | result | holds? |";

// The paper's section titles (its sections are unnumbered), from the paper's text.
const std::set<std::string> kPaperSections = {"Abstract",
                                              "Introduction",
                                              "An Overview of the Approach",
                                              "Related work",
                                              "A Visual Feedback Controller",
                                              "Estimation",
                                              "Reducing System Dimensionality",
                                              "System Stability",
                                              "Calibration Sensitivity",
                                              "Choosing Setpoints and Controlling Trajectory",
                                              "Experiments",
                                              "Positioning Accuracy",
                                              "Stability",
                                              "Conclusions"};

// Every title a section cell names ("Experiments: Stability, eq. 22; Abstract" names
// Experiments, Stability and Abstract): the words before each ',' or '(' of each part.
std::vector<std::string> SectionTitles(const std::string& cell) {
  std::vector<std::string> titles;
  std::stringstream parts(cell);
  for (std::string part; std::getline(parts, part, ';');) {
    part = part.substr(0, part.find_first_of(",("));
    std::stringstream names(part);
    for (std::string name; std::getline(names, name, ':');) {
      name.erase(0, name.find_first_not_of(' '));
      name.erase(name.find_last_not_of(' ') + 1);
      titles.push_back(name);
    }
  }
  return titles;
}

TEST_F(ReproduceCli, RegeneratesTheReportWithTheSameVerdicts) {
  const fs::path out = dir_ / "reports" / "paper";
  // Run from the source folder: the report reads data/ relative to it.
  const Result r =
      Shell(Quote(VERGENCE_BINARY) + " reproduce --threads 2 --out " + Quote(out.string()), dir_,
            VERGENCE_SOURCE_DIR);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string readme = Slurp(out / "README.md");
  const std::string committed_md = Slurp(fs::path(VERGENCE_SOURCE_DIR) / "reports/paper/README.md");
  const auto claims = TableRows(readme, kClaimsHeader);
  const auto checks = TableRows(readme, kChecksHeader);
  // The two tables say the same as the committed report's, row by row (one claim of the paper
  // is reported as not reproduced there, honestly).
  ASSERT_GT(claims.size(), 8u);
  ASSERT_GT(checks.size(), 3u);
  EXPECT_EQ(Verdicts(claims), Verdicts(TableRows(committed_md, kClaimsHeader)));
  EXPECT_EQ(Verdicts(checks), Verdicts(TableRows(committed_md, kChecksHeader)));

  // The claims table holds the paper's statements only, each once, with the paper's section.
  const std::regex citation(R"(\bissues?\s*#?\d+|\(issues?\)|\(notes\))", std::regex::icase);
  std::set<std::string> seen;
  int one_pixel_rows = 0;
  for (const auto& row : claims) {
    ASSERT_EQ(row.size(), 4u) << row.front();
    EXPECT_TRUE(seen.insert(row[0]).second) << "twice: " << row[0];
    EXPECT_FALSE(std::regex_search(row[0], citation)) << row[0];
    const auto titles = SectionTitles(row[1]);
    EXPECT_FALSE(titles.empty()) << row[0];
    for (const std::string& t : titles) {
      EXPECT_TRUE(kPaperSections.count(t))
          << "not a section of the paper: '" << t << "' (" << row[0] << ")";
    }
    // The paper's one-pixel prediction (2.75 mm in depth) is one statement: one row.
    one_pixel_rows += row[0].find("2.75 mm") != std::string::npos;
  }
  EXPECT_EQ(one_pixel_rows, 1);
  // The toolkit's checks are not the paper's claims and cite no issue either.
  for (const auto& row : checks) {
    ASSERT_EQ(row.size(), 3u) << row.front();
    EXPECT_FALSE(seen.count(row[0])) << "in both tables: " << row[0];
    EXPECT_FALSE(std::regex_search(row[0], citation)) << row[0];
  }
  // The Figure 6 sweep is an explanation (a fitted free parameter), in neither table, and says
  // how many of the swept models fit.
  const size_t explanations = readme.find("\n## Explanations\n");
  ASSERT_NE(explanations, std::string::npos);
  const std::string expl =
      readme.substr(explanations, readme.find("\n## ", explanations + 1) - explanations);
  std::smatch fit;
  ASSERT_TRUE(std::regex_search(expl, fit, std::regex(R"((\d+) of (\d+) swept models fit)")));
  EXPECT_LE(std::stoi(fit[1]), std::stoi(fit[2]));
  EXPECT_NE(expl.find("fit of a free parameter"), std::string::npos);
  for (const auto& rows : {claims, checks}) {
    for (const auto& row : rows) EXPECT_EQ(row[0].find("swept"), std::string::npos) << row[0];
  }

  // The summary line counts the paper's claims alone, the toolkit's checks apart.
  int holding = 0, checks_holding = 0;
  for (const auto& row : claims) holding += row.back() == "yes";
  for (const auto& row : checks) checks_holding += row.back() == "yes";
  EXPECT_NE(
      r.out.find("reproduce: " + std::to_string(holding) + " of " + std::to_string(claims.size()) +
                 " paper claims hold; " + std::to_string(checks_holding) + " of " +
                 std::to_string(checks.size()) + " toolkit checks hold"),
      std::string::npos)
      << r.out;
  // The report and every figure the committed report has.
  EXPECT_NE(readme.find("Generated by `vergence reproduce`"), std::string::npos);
  EXPECT_NE(readme.find("Run time:"), std::string::npos);
  int figures = 0;
  for (const auto& e : fs::directory_iterator(fs::path(VERGENCE_SOURCE_DIR) / "reports/paper")) {
    if (e.path().extension() != ".png") continue;
    ++figures;
    const fs::path made = out / e.path().filename();
    ASSERT_TRUE(fs::exists(made)) << made;
    EXPECT_GT(fs::file_size(made), 1000u) << made;
    EXPECT_NE(readme.find(e.path().filename().string()), std::string::npos)
        << "README.md does not show " << e.path().filename();
  }
  EXPECT_GT(figures, 5);
  // The calibration comparison goes beside the report folder, the batch run under it.
  EXPECT_TRUE(fs::exists(dir_ / "reports" / "calibration.md"));
  EXPECT_TRUE(fs::exists(out / "manifest" / "results.csv"));
  EXPECT_TRUE(fs::exists(out / "manifest" / "report.md"));
  EXPECT_TRUE(fs::exists(out / "manifest" / "report.html"));
  // The claims as data are the README's two tables, row by row; the index page is written
  // (its contents: tests/html/batch_pages.py).
  const nlohmann::json data = nlohmann::json::parse(Slurp(out / "claims.json"));
  ASSERT_EQ(data["claims"].size(), claims.size());
  for (size_t i = 0; i < claims.size(); ++i) {
    EXPECT_EQ(data["claims"][i]["claim"], claims[i][0]);
    EXPECT_EQ(data["claims"][i]["holds"].get<bool>(), claims[i][3] == "yes") << claims[i][0];
  }
  ASSERT_EQ(data["checks"].size(), checks.size());
  for (size_t i = 0; i < checks.size(); ++i) {
    EXPECT_EQ(data["checks"][i]["check"], checks[i][0]);
    EXPECT_EQ(data["checks"][i]["holds"].get<bool>(), checks[i][2] == "yes") << checks[i][0];
  }
  EXPECT_GT(fs::file_size(out / "index.html"), fs::file_size(out / "README.md"));
  // Nothing half-written is left behind.
  for (const auto& e : fs::recursive_directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
}

TEST_F(ReproduceCli, BadOptionsExitTwoBeforeWritingAnything) {
  const Result r = Run("reproduce --out " + Out("paper") + " --threads=-3");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "paper"));
}

}  // namespace
