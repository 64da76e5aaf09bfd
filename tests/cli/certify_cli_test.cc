// End to end: stability-map --certify and margin --certify through the real binary: the
// certified column agrees with the JSON's counts, the measures add up to the grid's extent,
// the documents validate against docs/schemas/, the planar margin brackets the closed form,
// and bad options exit 2 naming the option and leave no file.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.h"

namespace {

using vergence::testing::Quote;
using vergence::testing::Result;
using vergence::testing::Slurp;

class CertifyCli : public vergence::testing::CliTest {
 protected:
  // The document against docs/schemas/NAME with python3-jsonschema (both its APIs).
  void ExpectValid(const std::string& json_path, const std::string& schema) {
    const std::string script =
        "import json,sys,pathlib\n"
        "from jsonschema import Draft202012Validator\n"
        "d=pathlib.Path(sys.argv[1])\n"
        "s={p.name:json.loads(p.read_text()) for p in d.glob('*.schema.json')}\n"
        "doc=json.load(open(sys.argv[3]))\n"
        "try:\n"
        "  from referencing import Registry, Resource\n"
        "  reg=Registry().with_resources([(v['$id'],Resource.from_contents(v)) for v in "
        "s.values()])\n"
        "  v=Draft202012Validator(s[sys.argv[2]],registry=reg)\n"
        "except ImportError:\n"
        "  from jsonschema import RefResolver\n"
        "  v=Draft202012Validator(s[sys.argv[2]],resolver=RefResolver.from_schema(s[sys.argv[2]],"
        "store={x['$id']:x for x in s.values()}))\n"
        "errs=list(v.iter_errors(doc))\n"
        "[print(e.message) for e in errs]\n"
        "sys.exit(1 if errs else 0)\n";
    const std::string py = Write("validate.py", script);
    const Result r = vergence::testing::Shell("/usr/bin/python3 " + Quote(py) + " " +
                                                  Quote(Src("docs/schemas")) + " " + schema + " " +
                                                  Quote(json_path),
                                              dir_);
    EXPECT_EQ(r.code, 0) << r.out << r.err;
  }
};

TEST_F(CertifyCli, PlanarMapWritesTheLabelsTheirCountsAndMeasures) {
  const Result r =
      Run("stability-map planar --baseline 2 --theta 10,-10 --x=-3:3:41 --z 0.05:6:40 --certify "
          "--certify-min-cell 0.02 --quiet --csv " +
          Out("m.csv") + " --json " + Out("m.json") + " --png " + Out("m.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  auto cols = vergence::testing::CsvColumns(Slurp(Out("m.csv")));
  ASSERT_EQ(cols["certified"].size(), 41u * 40u);
  std::map<std::string, int64_t> counts;
  for (size_t i = 0; i < cols["certified"].size(); ++i) {
    ++counts[cols["certified"][i]];
    // A proved cell's own sample agrees with the sampled criterion.
    if (cols["certified"][i] == "proved_stable") {
      EXPECT_EQ(cols["stable"][i], "1") << i;
    }
    if (cols["certified"][i] == "proved_unstable") {
      EXPECT_EQ(cols["valid"][i], "1") << i;
      EXPECT_EQ(cols["stable"][i], "0") << i;
    }
  }
  const auto j = nlohmann::json::parse(Slurp(Out("m.json")));
  const auto& c = j["certified"];
  double sum = 0;
  for (const char* label : {"undecided", "proved_stable", "proved_unstable", "invalid"}) {
    EXPECT_EQ(c["cells"][label].get<int64_t>(), counts[label]) << label;
    sum += c["measure"][label].get<double>();
  }
  EXPECT_GT(counts["proved_stable"], 200);
  EXPECT_GT(counts["proved_unstable"], 200);
  const double step_x = 6.0 / 40, step_z = 5.95 / 39;
  EXPECT_NEAR(c["total_measure"].get<double>(), (6 + step_x) * (5.95 + step_z), 1e-9);
  EXPECT_NEAR(sum, c["total_measure"].get<double>(), 1e-9);
  EXPECT_EQ(c["measure_unit"], "m^2");
  EXPECT_DOUBLE_EQ(c["min_cell"].get<double>(), 0.02);
  EXPECT_GT(Slurp(Out("m.png")).size(), 1000u);
  ExpectValid(Out("m.json"), "stability-map.schema.json");
}

TEST_F(CertifyCli, RigVolumeAndSampledModel) {
  const Result r = Run("stability-map rig --estimate " + Rig() +
                       " --perturb inward=6 --volume --x=-0.1:0.1:5 --y=-0.1:0.1:5 "
                       "--z=-0.1:0.1:5 --certify --model sampled --gain 10 --quiet --json " +
                       Out("v.json") + " --csv " + Out("v.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(Out("v.json")));
  const auto& c = j["certified"];
  EXPECT_EQ(c["model"], "sampled");
  EXPECT_EQ(c["measure_unit"], "m^3");
  EXPECT_EQ(c["sampled"]["delay"], 1);
  int64_t cells = 0;
  for (const auto& [label, n] : c["cells"].items()) cells += n.get<int64_t>();
  EXPECT_EQ(cells, 125);
  auto cols = vergence::testing::CsvColumns(Slurp(Out("v.csv")));
  for (size_t i = 0; i < cols["certified"].size(); ++i) {
    if (cols["certified"][i] == "proved_stable") {
      EXPECT_EQ(cols["disc_stable"][i], "1") << i;
    }
    if (cols["certified"][i] == "proved_unstable") {
      EXPECT_EQ(cols["disc_stable"][i], "0") << i;
    }
  }
  ExpectValid(Out("v.json"), "stability-map.schema.json");
}

TEST_F(CertifyCli, BadCertifyOptionsExitTwoAndLeaveNoFile) {
  const int before = CountFiles();
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"stability-map planar --baseline 2 --theta 5,-5 --x=-1:1:5 --z 1:2:5 "
       "--certify-min-cell 0.1",
       "--certify-min-cell needs --certify"},
      {"stability-map planar --baseline 2 --theta 5,-5 --x=-1:1:5 --z 1:2:5 --certify "
       "--certify-min-cell -1",
       "--certify-min-cell"},
      {"stability-map rig --estimate " + Rig() +
           " --perturb inward=3 --plane xz --at 0 --x=-0.1:0.1:5 --z=-0.1:0.1:5 --certify "
           "--projection position",
       "drop1..drop4"},
      {"stability-map planar --baseline 2 --theta 5,-5 --x=-1:1:5 --z 1:2:5 --certify "
       "--model sampled --latency 0.09",
       "whole-sample delay"},
      {"margin --estimate " + Rig() + " --region point:0,0,0 --family inward --certify",
       "rig margins are certified for yaw"},
      {"margin --estimate " + Rig() +
           " --region point:0,0,0 --family rot=1deg --certify --projection position",
       "drop1..drop4"},
      {"margin --planar 2 --region point:0,6 --family inward --certify --radius 3", "--radius"},
  };
  for (const Case& c : cases) {
    const Result r = Run(c.args + " --json " + Out("bad.json"));
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_EQ(CountFiles(), before);
}

TEST_F(CertifyCli, PlanarMarginBracketsTheClosedForm) {
  const Result r =
      Run("margin --planar 2 --region point:0,6 --family inward --certify --quiet "
          "--json " +
          Out("g.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(Out("g.json")));
  const double closed = std::atan(1.0 / 6) * 180 / M_PI;  // 9.462 deg
  const auto& c = j["certified"];
  EXPECT_LE(c["rho_lo"].get<double>(), closed);
  EXPECT_GE(c["rho_hi"].get<double>(), closed * (1 - 1e-5));
  EXPECT_LT(c["relative_gap"].get<double>(), 0.01);
  EXPECT_FALSE(c["region_continuous"].get<bool>());
  ExpectValid(Out("g.json"), "margin.schema.json");
  const Result text = Run("margin --planar 2 --region point:0,6 --family inward --certify --quiet");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("rho_lo"), std::string::npos);
  EXPECT_NE(text.out.find("gap"), std::string::npos);
}

}  // namespace
