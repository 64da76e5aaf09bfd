#include "vergence/io/motions_csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>

#include "vergence/io/csv.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"

namespace vergence::io {
namespace {

class Located {
 public:
  Located(const std::string& source, int line) : source_(source), line_(line) {}
  [[noreturn]] void Fail(const CsvField& f, const std::string& name, int index,
                         const std::string& what) const {
    throw InputError(source_ + ":" + std::to_string(line_) + ":" + std::to_string(f.column) +
                     ": column '" + name + "' (field " + std::to_string(index + 1) + "): " + what);
  }
  // A required finite number.
  double Number(const CsvField& f, const std::string& name, int index) const {
    double v = 0;
    if (!ParseNumber(f.text, &v)) {
      Fail(f, name, index,
           f.text.empty() ? "expected a number, the field is empty"
                          : "expected a number, got '" + f.text + "'");
    }
    if (!std::isfinite(v)) Fail(f, name, index, "expected a finite number, got '" + f.text + "'");
    return v;
  }
  // An observation: empty or nan = missing; otherwise a finite number.
  std::optional<double> Pixel(const CsvField& f, const std::string& name, int index) const {
    if (f.text.empty() || f.text == "nan" || f.text == "NaN" || f.text == "NAN") {
      return std::nullopt;
    }
    double v = 0;
    if (!ParseNumber(f.text, &v)) {
      Fail(f, name, index,
           "expected a pixel coordinate (a number; empty or nan = not tracked), got '" + f.text +
               "'");
    }
    if (!std::isfinite(v)) {
      Fail(f, name, index,
           "expected a finite pixel coordinate (empty or nan = not tracked), got '" + f.text + "'");
    }
    return v;
  }

 private:
  static bool ParseNumber(const std::string& t, double* v) {
    if (t.empty()) return false;
    const char* b = t.data();
    const char* e = t.data() + t.size();
    if (*b == '+') ++b;
    auto [ptr, ec] = std::from_chars(b, e, *v);
    return ec == std::errc() && ptr == e;
  }
  const std::string& source_;
  int line_;
};

}  // namespace

MotionLog ParseMotions(const std::string& text, const std::string& source,
                       const MotionReadOptions& options) {
  MotionLog log;
  log.source = source;
  const std::vector<std::pair<int, std::string>> lines = CsvContentLines(text);
  Require(!lines.empty(),
          "empty file: expected a header row naming the columns (t,x,y,z,u1,v1,...) of a "
          "vergence.motions/1 log",
          source);

  // Header.
  const int header_line = lines[0].first;
  const std::vector<CsvField> header = SplitCsvLine(lines[0].second);
  std::map<std::string, int> index;
  for (size_t k = 0; k < header.size(); ++k) {
    const CsvField& f = header[k];
    const std::string where = source + ":" + std::to_string(header_line) + ":" +
                              std::to_string(f.column) + ": header field " + std::to_string(k + 1);
    if (f.text.empty()) throw InputError(where + ": empty column name");
    auto [it, inserted] = index.emplace(f.text, static_cast<int>(k));
    if (!inserted) {
      throw InputError(where + ": duplicate column name '" + f.text + "' (also field " +
                       std::to_string(it->second + 1) + ")");
    }
  }
  const std::string header_where = source + ":" + std::to_string(header_line) + ": header: ";
  auto column = [&](const std::string& name) {
    auto it = index.find(name);
    return it == index.end() ? -1 : it->second;
  };
  const int ct = column("t");
  int cxyz[3];
  for (int k = 0; k < 3; ++k) {
    const std::string name(1, "xyz"[k]);
    cxyz[k] = column(name);
    if (cxyz[k] < 0) {
      throw InputError(header_where + "missing required column '" + name +
                       "' (a vergence.motions/1 log needs x,y,z in metres and u1,v1,... pixels)");
    }
  }
  const char* qnames[4] = {"qw", "qx", "qy", "qz"};
  int cq[4];
  int nq = 0;
  for (int k = 0; k < 4; ++k) {
    cq[k] = column(qnames[k]);
    nq += cq[k] >= 0;
  }
  if (nq != 0 && nq != 4) {
    std::string missing;
    for (int k = 0; k < 4; ++k) {
      if (cq[k] < 0) missing += std::string(missing.empty() ? "" : ", ") + qnames[k];
    }
    throw InputError(header_where + "orientation columns qw,qx,qy,qz go together; missing " +
                     missing);
  }
  log.has_orientations = nq == 4;
  // Cameras: the largest i with a u_i or v_i column; all of 1..N must be present.
  int n = 0;
  for (const auto& [name, k] : index) {
    if (name.size() >= 2 && (name[0] == 'u' || name[0] == 'v') &&
        name.find_first_not_of("0123456789", 1) == std::string::npos && name[1] != '0') {
      n = std::max(n, std::stoi(name.substr(1, 6)));
    }
  }
  std::vector<int> cu(n), cv(n);
  for (int i = 0; i < n; ++i) {
    cu[i] = column("u" + std::to_string(i + 1));
    cv[i] = column("v" + std::to_string(i + 1));
    for (int uv = 0; uv < 2; ++uv) {
      if ((uv == 0 ? cu[i] : cv[i]) < 0) {
        throw InputError(header_where + "missing required column '" + std::string(uv ? "v" : "u") +
                         std::to_string(i + 1) + "' (cameras are numbered 1.." + std::to_string(n) +
                         " and each needs u_i and v_i)");
      }
    }
  }
  if (options.require_pixels && n == 0) {
    throw InputError(header_where +
                     "missing required column 'u1' (pixel coordinates u1,v1 of camera 1, "
                     "u2,v2 of camera 2, ...)");
  }
  log.num_cameras = n;

  // Rows.
  for (size_t r = 1; r < lines.size(); ++r) {
    const auto& [number, line] = lines[r];
    const std::vector<CsvField> fields = SplitCsvLine(line);
    if (fields.size() != header.size()) {
      throw InputError(source + ":" + std::to_string(number) + ":1: expected " +
                       std::to_string(header.size()) +
                       " comma-separated fields (as in the header " + "on line " +
                       std::to_string(header_line) + "), got " + std::to_string(fields.size()));
    }
    const Located at(source, number);
    MotionSample s;
    s.line = number;
    s.t = ct >= 0 ? at.Number(fields[ct], "t", ct) : static_cast<double>(log.samples.size());
    for (int k = 0; k < 3; ++k) {
      s.position[k] = at.Number(fields[cxyz[k]], std::string(1, "xyz"[k]), cxyz[k]);
    }
    if (log.has_orientations) {
      double q[4];
      for (int k = 0; k < 4; ++k) q[k] = at.Number(fields[cq[k]], qnames[k], cq[k]);
      const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      if (!(std::abs(norm - 1.0) <= 1e-3)) {
        at.Fail(fields[cq[0]], "qw", cq[0],
                "the quaternion (qw,qx,qy,qz) must have unit norm, its norm is " +
                    std::to_string(norm));
      }
      s.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
    }
    s.pixels.resize(n);
    for (int i = 0; i < n; ++i) {
      const std::string un = "u" + std::to_string(i + 1), vn = "v" + std::to_string(i + 1);
      const std::optional<double> u = at.Pixel(fields[cu[i]], un, cu[i]);
      const std::optional<double> v = at.Pixel(fields[cv[i]], vn, cv[i]);
      // Either field missing: not tracked (the formats example has "436.244,," itself).
      if (u && v) s.pixels[i] = Eigen::Vector2d(*u, *v);
    }
    log.samples.push_back(std::move(s));
  }
  Require(options.allow_empty || !log.samples.empty(),
          "no samples: the file has a header row but no data rows", source);
  return log;
}

MotionLog ReadMotions(const std::string& path, const MotionReadOptions& options) {
  return ParseMotions(ReadFile(path), path, options);
}

std::vector<PointObservation> ParsePointObservations(const std::string& text,
                                                     const std::string& source, int num_samples,
                                                     int num_cameras) {
  // One line at a time (a board recording has millions): the header, then the rows.
  std::vector<PointObservation> out;
  out.reserve(std::count(text.begin(), text.end(), '\n'));
  const char* names[5] = {"idx", "cam", "point_id", "u", "v"};
  int col[5];
  size_t header_size = 0;
  ForEachCsvContentLine(text, [&](int number, const std::string& line) {
    if (header_size == 0) {
      const std::vector<CsvField> header = SplitCsvLine(line);
      header_size = header.size();
      std::map<std::string, int> index;
      for (size_t k = 0; k < header.size(); ++k) {
        auto [it, inserted] = index.emplace(header[k].text, static_cast<int>(k));
        if (!inserted) {
          throw InputError(source + ":" + std::to_string(number) + ":" +
                           std::to_string(header[k].column) + ": header field " +
                           std::to_string(k + 1) + ": duplicate column name '" + header[k].text +
                           "'");
        }
      }
      for (int k = 0; k < 5; ++k) {
        auto it = index.find(names[k]);
        if (it == index.end()) {
          throw InputError(source + ":" + std::to_string(number) +
                           ": header: missing required column '" + names[k] +
                           "' (expected idx,cam,point_id,u,v)");
        }
        col[k] = it->second;
      }
      return;
    }
    const std::vector<CsvField> f = SplitCsvLine(line);
    if (f.size() != header_size) {
      throw InputError(source + ":" + std::to_string(number) + ":1: expected " +
                       std::to_string(header_size) + " comma-separated fields, got " +
                       std::to_string(f.size()));
    }
    const Located at(source, number);
    double v[5];
    for (int k = 0; k < 5; ++k) v[k] = at.Number(f[col[k]], names[k], col[k]);
    const int bound[3] = {num_samples, num_cameras, 1 << 20};
    for (int k = 0; k < 3; ++k) {
      if (v[k] != std::floor(v[k]) || v[k] < 0 || v[k] >= bound[k]) {
        at.Fail(f[col[k]], names[k], col[k],
                "expected a whole number from 0 to " + std::to_string(bound[k] - 1) + ", got '" +
                    f[col[k]].text + "'");
      }
    }
    out.push_back({static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]),
                   Eigen::Vector2d(v[3], v[4]), number});
  });
  Require(header_size > 0, "empty file: expected a header row idx,cam,point_id,u,v", source);
  Require(!out.empty(), "no observations: the file has a header row but no data rows", source);
  return out;
}

std::vector<PointObservation> ReadPointObservations(const std::string& path, int num_samples,
                                                    int num_cameras) {
  return ParsePointObservations(ReadFile(path), path, num_samples, num_cameras);
}

std::string MotionsToCsv(const MotionLog& log, const std::vector<std::string>& comments) {
  std::string out;
  out.reserve(64 + log.samples.size() * (48 + 20 * log.num_cameras));
  for (const std::string& c : comments) out += "# " + c + "\n";
  out += "t,x,y,z";
  if (log.has_orientations) out += ",qw,qx,qy,qz";
  for (int i = 1; i <= log.num_cameras; ++i) {
    out += ",u" + std::to_string(i) + ",v" + std::to_string(i);
  }
  out += "\n";
  for (const MotionSample& s : log.samples) {
    AppendFixed(&out, s.t, 4);
    for (int k = 0; k < 3; ++k) {
      out += ',';
      AppendFixed(&out, s.position[k], 9);
    }
    if (log.has_orientations) {
      const double q[4] = {s.orientation.w(), s.orientation.x(), s.orientation.y(),
                           s.orientation.z()};
      for (double v : q) {
        out += ',';
        AppendFixed(&out, v, 9);
      }
    }
    for (int i = 0; i < log.num_cameras; ++i) {
      const bool has = i < static_cast<int>(s.pixels.size()) && s.pixels[i].has_value();
      out += ',';
      if (has) AppendFixed(&out, (*s.pixels[i])[0], 4);
      out += ',';
      if (has) AppendFixed(&out, (*s.pixels[i])[1], 4);
    }
    out += '\n';
  }
  return out;
}

}  // namespace vergence::io
