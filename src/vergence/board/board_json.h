// vergence.board/1: a board as JSON (docs/formats.md, "Boards"; docs/schemas/board.schema.json):
// its parameters, its extent and every point a detector reports with its id and board-frame
// coordinates, with the markers' corners.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vergence/board/board.h"

namespace vergence::board {

inline constexpr const char* kBoardFormat = "vergence.board/1";

nlohmann::json BoardToJson(const Board& board);
std::string BoardToJsonText(const Board& board);

// The board a vergence.board/1 document describes. Its parameters make the board
// (MakeBoard); its "points" must be that board's (ids and coordinates within 1 µm), so a file
// edited by hand cannot disagree with its parameters. Throws InputError naming `source`, the
// field and what was expected.
Board BoardFromJson(const nlohmann::json& doc, const std::string& source);
Board ParseBoardJson(const std::string& text, const std::string& source);
Board ReadBoard(const std::string& path);

}  // namespace vergence::board
