#include "vergence/board/kalibr.h"

#include <yaml-cpp/yaml.h>

#include <cmath>

#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/suggest.h"

namespace vergence::board {
namespace {

int LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

const YAML::Node Key(const YAML::Node& doc, const std::string& key, const std::string& source) {
  const YAML::Node n = doc[key];
  Require(n.IsDefined() && n.IsScalar(), "missing (expected a number)", source, LineOf(doc), key);
  return n;
}

double Number(const YAML::Node& doc, const std::string& key, const std::string& source) {
  const YAML::Node n = Key(doc, key, source);
  double v = 0;
  Require(YAML::convert<double>::decode(n, v) && std::isfinite(v),
          "expected a number, got '" + n.Scalar() + "'", source, LineOf(n), key);
  return v;
}

// A size in metres (a tag's side, a square, a spacing): within (0, 10] as the board's sizes
// (board.h), named by the file's key and line rather than by the board option it becomes.
double Length(const YAML::Node& doc, const std::string& key, const std::string& source) {
  const double v = Number(doc, key, source);
  Require(v > 0 && v <= 10,
          "expected a length in metres in (0, 10], got '" + doc[key].Scalar() + "'", source,
          LineOf(doc[key]), key);
  return v;
}

int Count(const YAML::Node& doc, const std::string& key, const std::string& source) {
  const YAML::Node n = Key(doc, key, source);
  int v = 0;
  Require(YAML::convert<int>::decode(n, v) && v >= 1,
          "expected a whole number >= 1, got '" + n.Scalar() + "'", source, LineOf(n), key);
  return v;
}

}  // namespace

BoardOptions ParseKalibrTarget(const std::string& text, const std::string& source) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(Where(source, e.mark.line >= 0 ? e.mark.line + 1 : 0) + "not YAML (" + e.msg +
                     ")");
  }
  Require(doc.IsMap(), "expected a Kalibr target (a YAML map with target_type)", source);
  const YAML::Node type = doc["target_type"];
  Require(type.IsDefined() && type.IsScalar(),
          "missing (expected aprilgrid, checkerboard or circlegrid)", source, LineOf(doc),
          "target_type");
  const std::vector<std::string> types = {"aprilgrid", "checkerboard", "circlegrid"};
  // The message names the file, line and field itself: no parameter reference around it.
  size_t kind = 0;
  try {
    kind = util::ParseChoice("", type.Scalar(), types);
  } catch (const InputError& e) {
    throw InputError(Where(source, LineOf(type), "target_type") + e.message());
  }
  BoardOptions o;
  if (kind == 0) {
    o.type = "apriltag-grid";
    o.cols = Count(doc, "tagCols", source);
    o.rows = Count(doc, "tagRows", source);
    o.square = Length(doc, "tagSize", source);
    o.spacing = Number(doc, "tagSpacing", source);
    Require(o.spacing >= 0 && o.spacing <= 10,
            "expected the gap between tags over their side, a ratio in [0, 10], got '" +
                doc["tagSpacing"].Scalar() + "'",
            source, LineOf(doc["tagSpacing"]), "tagSpacing");
    o.dictionary = "tag36h11";
  } else if (kind == 1) {
    o.type = "checkerboard";
    o.cols = Count(doc, "targetCols", source) + 1;
    o.rows = Count(doc, "targetRows", source) + 1;
    const double row = Length(doc, "rowSpacingMeters", source);
    const double col = Length(doc, "colSpacingMeters", source);
    Require(std::abs(row - col) <= 1e-9 * std::max(std::abs(row), std::abs(col)),
            "rowSpacingMeters " + std::to_string(row) + " and colSpacingMeters " +
                std::to_string(col) + " differ (a board has square squares)",
            source, LineOf(doc["colSpacingMeters"]), "colSpacingMeters");
    o.square = row;
  } else {
    o.type = "circles";
    o.cols = Count(doc, "targetCols", source);
    o.rows = Count(doc, "targetRows", source);
    o.square = Length(doc, "spacingMeters", source);
    const YAML::Node asym = doc["asymmetricGrid"];
    bool asymmetric = false;
    if (asym.IsDefined()) {
      Require(asym.IsScalar() && YAML::convert<bool>::decode(asym, asymmetric),
              "expected true or false, got '" + (asym.IsScalar() ? asym.Scalar() : "") + "'",
              source, LineOf(asym), "asymmetricGrid");
    }
    Require(!asymmetric,
            "an asymmetric Kalibr circle grid is not supported (its point order differs from "
            "OpenCV's): make the board with type asymmetric-circles",
            source, LineOf(asym), "asymmetricGrid");
  }
  return o;
}

BoardOptions ReadKalibrTarget(const std::string& path) {
  return ParseKalibrTarget(ReadFile(path), path);
}

}  // namespace vergence::board
