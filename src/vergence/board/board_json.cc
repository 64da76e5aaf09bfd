#include "vergence/board/board_json.h"

#include <cmath>

#include "vergence/io/json_text.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"

namespace vergence::board {
namespace {

using nlohmann::json;

json Point3(const Eigen::Vector3d& p) { return json::array({p.x(), p.y(), p.z()}); }

const json& Field(const json& doc, const std::string& key, const std::string& expected,
                  const std::string& source) {
  Require(doc.contains(key), "missing (expected " + expected + ")", source, 0, key);
  return doc[key];
}

double Number(const json& j, const std::string& source, const std::string& field) {
  Require(j.is_number(), "expected a number, got " + std::string(j.type_name()), source, 0, field);
  const double v = j.get<double>();
  Require(std::isfinite(v), "expected a finite number", source, 0, field);
  return v;
}

int Integer(const json& j, const std::string& source, const std::string& field) {
  Require(j.is_number_integer(), "expected an integer, got " + j.dump(), source, 0, field);
  const auto v = j.get<int64_t>();
  Require(v >= -1000000000 && v <= 1000000000, "expected an integer of at most 9 digits", source, 0,
          field);
  return static_cast<int>(v);
}

// The JSON field of a BoardOptions parameter.
std::string FieldOf(const std::string& parameter) {
  return parameter == "size" ? "cols" : parameter;
}

}  // namespace

json BoardToJson(const Board& b) {
  json doc;
  doc["format"] = kBoardFormat;
  doc["type"] = BoardTypeName(b.type);
  doc["cols"] = b.cols;
  doc["rows"] = b.rows;
  doc["square"] = b.square;
  const bool has_marker = b.type != BoardType::kCheckerboard && b.type != BoardType::kAprilTagGrid;
  doc["marker"] = has_marker ? json(b.marker) : json(nullptr);
  doc["spacing"] = b.type == BoardType::kAprilTagGrid ? json(b.spacing) : json(nullptr);
  doc["dictionary"] = b.dictionary.empty() ? json(nullptr) : json(b.dictionary);
  doc["first_id"] = b.first_id;
  doc["legacy"] = b.legacy;
  doc["units"] = "m";
  doc["frame"] =
      "origin at the bottom-left corner of the pattern as printed, x right, y up, z out of the "
      "board";
  doc["width"] = b.width;
  doc["height"] = b.height;
  doc["description"] = Describe(b);
  json points = json::array();
  for (const BoardPoint& p : b.points)
    points.push_back({{"id", p.id}, {"xyz", Point3(p.position)}});
  doc["points"] = std::move(points);
  json markers = json::array();
  for (const BoardMarker& m : b.markers) {
    json corners = json::array();
    for (const Eigen::Vector3d& c : m.corners) corners.push_back(Point3(c));
    markers.push_back({{"id", m.id}, {"corners", std::move(corners)}});
  }
  doc["markers"] = std::move(markers);
  return doc;
}

std::string BoardToJsonText(const Board& board) { return BoardToJson(board).dump(1) + "\n"; }

Board BoardFromJson(const json& doc, const std::string& source) {
  Require(doc.is_object(), "expected a JSON object with \"format\": \"vergence.board/1\"", source);
  const json& format = Field(doc, "format", "\"vergence.board/1\"", source);
  Require(format.is_string() && format.get<std::string>() == kBoardFormat,
          "expected \"vergence.board/1\", got " + format.dump(), source, 0, "format");
  if (doc.contains("units")) {
    Require(doc["units"] == "m", "only \"m\" (metres) is supported, got " + doc["units"].dump(),
            source, 0, "units");
  }
  BoardOptions o;
  const json& type = Field(doc, "type", "a board type", source);
  Require(type.is_string(), "expected a string (a board type), got " + type.dump(), source, 0,
          "type");
  o.type = type.get<std::string>();
  o.cols = Integer(Field(doc, "cols", "the number of columns", source), source, "cols");
  o.rows = Integer(Field(doc, "rows", "the number of rows", source), source, "rows");
  o.square = Number(Field(doc, "square", "a length in metres", source), source, "square");
  for (const char* key : {"marker", "spacing"}) {
    if (doc.contains(key) && !doc[key].is_null()) {
      (std::string(key) == "marker" ? o.marker : o.spacing) = Number(doc[key], source, key);
    }
  }
  if (doc.contains("dictionary") && !doc["dictionary"].is_null()) {
    Require(doc["dictionary"].is_string(), "expected a string, got " + doc["dictionary"].dump(),
            source, 0, "dictionary");
    o.dictionary = doc["dictionary"].get<std::string>();
  }
  if (doc.contains("first_id")) o.first_id = Integer(doc["first_id"], source, "first_id");
  if (doc.contains("legacy")) {
    Require(doc["legacy"].is_boolean(), "expected true or false, got " + doc["legacy"].dump(),
            source, 0, "legacy");
    o.legacy = doc["legacy"].get<bool>();
  }
  Board b;
  try {
    b = MakeBoard(o);
  } catch (const InputError& e) {
    std::string message = WithFieldNames(e.message());
    const std::string prefix = e.parameter() + ": ";
    if (!e.parameter().empty() && message.rfind(prefix, 0) == 0) message.erase(0, prefix.size());
    throw InputError(Where(source, 0, FieldOf(e.parameter())) + message);
  }
  const json& points = Field(doc, "points", "the board's points", source);
  Require(points.is_array() && points.size() == b.points.size(),
          "expected the board's " + std::to_string(b.points.size()) + " points, got " +
              (points.is_array() ? std::to_string(points.size()) : std::string(points.type_name())),
          source, 0, "points");
  for (size_t k = 0; k < points.size(); ++k) {
    const std::string field = "points[" + std::to_string(k) + "]";
    const json& p = points[k];
    Require(p.is_object() && p.contains("id") && p.contains("xyz") && p["xyz"].is_array() &&
                p["xyz"].size() == 3,
            "expected {\"id\": ID, \"xyz\": [x, y, z]}", source, 0, field);
    const int id = Integer(p["id"], source, field + ".id");
    Eigen::Vector3d xyz;
    for (int i = 0; i < 3; ++i) {
      xyz[i] = Number(p["xyz"][i], source, field + ".xyz[" + std::to_string(i) + "]");
    }
    const BoardPoint& expected = b.points[k];
    Require(id == expected.id && (xyz - expected.position).norm() < 1e-6,
            "expected point " + std::to_string(expected.id) +
                " at the position the board's "
                "parameters give (" +
                std::to_string(expected.position.x()) + ", " +
                std::to_string(expected.position.y()) + ", 0), got point " + std::to_string(id) +
                " at (" + std::to_string(xyz.x()) + ", " + std::to_string(xyz.y()) + ", " +
                std::to_string(xyz.z()) + ")",
            source, 0, field);
  }
  return b;
}

Board ParseBoardJson(const std::string& text, const std::string& source) {
  return BoardFromJson(io::ParseJson(text, source), source);
}

Board ReadBoard(const std::string& path) { return ParseBoardJson(ReadFile(path), path); }

}  // namespace vergence::board
