// The marker dictionaries boards are drawn from and detected with: OpenCV's ArUco dictionaries
// (by OpenCV's names, "4X4_50" .. "7X7_1000", "ARUCO_ORIGINAL") and the AprilTag families of
// libapriltag ("tag36h11", "tag25h9").
#pragma once

#include <string>
#include <vector>

namespace vergence::board {

// The ArUco dictionaries by OpenCV's names.
std::vector<std::string> MarkerDictionaries();
// The AprilTag families.
std::vector<std::string> TagFamilies();

// How many markers (tags) the dictionary holds. Throws InputError naming the field
// "dictionary" for a name that is neither an ArUco dictionary nor a tag family.
int DictionarySize(const std::string& name);

// The cells of marker `id` from its black border inwards, row by row from the top as printed,
// `side` x `side` (ArUco: the bits with a one-cell black border; AprilTag: the black square of
// side width_at_border, without the white border outside it); true = black.
struct MarkerCells {
  int side = 0;
  std::vector<bool> black;  // side * side, row-major
};
MarkerCells CellsOf(const std::string& dictionary, int id);

}  // namespace vergence::board
