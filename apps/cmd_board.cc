// vergence board: a calibration board (vergence.board/1) and its printable SVG and PNG.
#include <cstdio>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "vergence/board/board.h"
#include "vergence/board/board_json.h"
#include "vergence/board/dictionary.h"
#include "vergence/board/draw.h"
#include "vergence/board/kalibr.h"
#include "vergence/imaging/image_file.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct BoardArgs {
  board::BoardOptions options;
  std::string size, from_kalibr, output, svg, png;
  double dpi = 300;
  bool quiet = false;
};

// "COLSxROWS" (7x5).
void ParseSize(const std::string& text, board::BoardOptions* o) {
  const size_t x = text.find_first_of("xX");
  auto whole = [](const std::string& s, int* v) {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos) {
      return false;
    }
    *v = std::stoi(s);
    return true;
  };
  Require(x != std::string::npos && whole(text.substr(0, x), &o->cols) &&
              whole(text.substr(x + 1), &o->rows),
          Parameter{"size"}, "expected COLSxROWS (e.g. 7x5), got '" + text + "'");
}

void Run(const BoardArgs& a, bool from_kalibr) {
  CheckOutputPaths({a.output, a.svg, a.png});
  board::BoardOptions options = a.options;
  if (from_kalibr) {
    options = board::ReadKalibrTarget(a.from_kalibr);
  } else {
    Require(!a.options.type.empty() && !a.size.empty() && a.options.square > 0,
            "--type, --size and --square are required without --from-kalibr");
    ParseSize(a.size, &options);
  }
  const board::Board b = board::MakeBoard(options);
  PendingOutputs files;
  files.Add(a.output, board::BoardToJsonText(b));
  if (!a.svg.empty()) files.Add(a.svg, board::BoardSvg(b));
  if (!a.png.empty()) files.Add(a.png, imaging::EncodePng(board::BoardImage(b, a.dpi)));
  files.WriteAll();
  if (board::HalfTurnSymmetric(b)) {
    PrintWarnings(
        {"this board looks the same turned by half a turn: track-markers --board "
         "decides each view's order from the robot poses (with --rig, predicted; without, "
         "from the views' consistency) and drops the views it cannot decide (a checkerboard "
         "with cols + rows odd, or an asymmetric circle grid with an odd number of rows, "
         "needs none of that)"});
  }
  if (!a.quiet && a.output != "-") {
    const Eigen::Vector2d page = board::PageSize(b) * 1000;
    std::printf("wrote %s: %s, %zu points; page %.1f x %.1f mm\n", a.output.c_str(),
                board::Describe(b).c_str(), b.points.size(), page.x(), page.y());
  }
}

}  // namespace

void RegisterBoard(CLI::App* app) {
  auto a = std::make_shared<BoardArgs>();
  CLI::App* cmd = app->add_subcommand(
      "board",
      "Make a calibration board: its vergence.board/1 file (every point a detector reports,\n"
      "with its id and board-frame coordinates), a printable SVG at exact scale and a PNG.\n"
      "Sizes in metres. --size counts squares (charuco, checkerboard), circles or tags.");
  Choices(cmd->add_option("--type", a->options.type, "board type"), board::BoardTypeNames());
  cmd->add_option("--size", a->size, "COLSxROWS: squares, circles or tags (e.g. 7x5)");
  cmd->add_option("--square", a->options.square,
                  "square side (charuco, checkerboard), centre distance (circles; asymmetric: "
                  "half the distance along a row) or tag size (apriltag-grid), m");
  cmd->add_option("--marker", a->options.marker,
                  "ChArUco marker side (default 0.75 square) or circle diameter (default 0.5 "
                  "square), m");
  cmd->add_option("--spacing", a->options.spacing,
                  "apriltag-grid: gap between tags as a ratio of the tag size (Kalibr's "
                  "tagSpacing, default 0.3)");
  std::vector<std::string> dictionaries = board::MarkerDictionaries();
  for (const std::string& f : board::TagFamilies()) dictionaries.push_back(f);
  Choices(cmd->add_option("--dictionary", a->options.dictionary,
                          "ArUco dictionary (charuco, default 4X4_50) or tag family "
                          "(apriltag-grid, default tag36h11)"),
          dictionaries);
  cmd->add_option("--first-id", a->options.first_id, "id of the first marker or tag (default 0)");
  cmd->add_flag("--legacy", a->options.legacy,
                "charuco: OpenCV's layout before 4.6 (an even number of rows starts with a white "
                "square holding the first marker)");
  CLI::Option* kalibr =
      cmd->add_option("--from-kalibr", a->from_kalibr,
                      "a Kalibr target YAML (aprilgrid, checkerboard, circlegrid) instead of "
                      "--type/--size/--square/...");
  for (const char* name : {"--type", "--size", "--square", "--marker", "--spacing", "--dictionary",
                           "--first-id", "--legacy"}) {
    kalibr->excludes(cmd->get_option(name));
  }
  cmd->add_option("-o,--output", a->output, "board file (vergence.board/1 JSON)")->required();
  cmd->add_option("--svg", a->svg, "printable SVG (1 user unit = 1 mm)");
  cmd->add_option("--png", a->png, "PNG of the page at --dpi");
  cmd->add_option("--dpi", a->dpi, "PNG resolution, dots per inch (default 300)");
  AddQuietFlag(cmd, &a->quiet);
  cmd->callback([a, kalibr] { Run(*a, kalibr->count() > 0); });
}

}  // namespace vergence::cli
