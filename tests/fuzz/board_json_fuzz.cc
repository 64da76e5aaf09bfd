// Fuzz target: the board file (board::ParseBoardJson, vergence.board/1) and Kalibr target files
// (board::ParseKalibrTarget), the same bytes to both. An accepted board is written back
// (board::BoardToJsonText) and read again: the same type, parameters and points. An accepted
// Kalibr target makes a board or is refused with an InputError.
#include "fuzz_common.h"
#include "vergence/board/board.h"
#include "vergence/board/board_json.h"
#include "vergence/board/kalibr.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = vergence::fuzz::Text(data, size);
  namespace board = vergence::board;
  vergence::fuzz::RunParser([&] {
    const board::Board b = board::ParseBoardJson(text, "fuzz.json");
    FUZZ_CHECK(!b.points.empty(), "a board without points accepted");
    FUZZ_CHECK(b.points.size() <= 4000000u, "board size bound");
    board::Board again;
    try {
      again = board::ParseBoardJson(board::BoardToJsonText(b), "rewritten.json");
    } catch (const vergence::InputError& e) {
      FUZZ_CHECK(false, std::string("the written board is rejected: ") + e.what());
    }
    FUZZ_CHECK(again.type == b.type && again.cols == b.cols && again.rows == b.rows &&
                   again.square == b.square && again.marker == b.marker &&
                   again.spacing == b.spacing && again.dictionary == b.dictionary &&
                   again.first_id == b.first_id && again.legacy == b.legacy &&
                   again.points.size() == b.points.size(),
               "board changed in the round trip");
    for (size_t k = 0; k < b.points.size(); ++k) {
      FUZZ_CHECK(
          again.points[k].id == b.points[k].id && again.points[k].position == b.points[k].position,
          "point changed in the round trip");
    }
  });
  vergence::fuzz::RunParser([&] {
    const board::BoardOptions o = board::ParseKalibrTarget(text, "fuzz.yaml");
    if (static_cast<long>(o.cols) * o.rows > 10000) return;  // a valid but large board
    board::MakeBoard(o);
  });
  return 0;
}
