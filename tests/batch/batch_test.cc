// Manifest parsing, sweep expansion, run ids, sharding, expectations and results tables.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "testing/input_error.h"
#include "vergence/batch/manifest.h"
#include "vergence/batch/results.h"
#include "vergence/batch/runner.h"
#include "vergence/util/error.h"

namespace vergence::batch {
namespace {

using nlohmann::json;

// The fixed manifest whose run ids are pinned below.
constexpr char kGolden[] = R"({
  "format": "vergence.batch/1",
  "defaults": {"baseline": 2},
  "experiments": [
    {"name": "cmp", "command": "compare-bounds",
     "params": {"x": "-3:3:21", "z": "0.05:6:20"},
     "sweep": {"alpha": [-10, 5, 15]}},
    {"name": "margin", "command": "margin",
     "params": {"planar": 2, "family": "inward+", "region": "point:0,${z}"},
     "sweep": {"$z": {"from": 4, "to": 5, "step": 0.5}}}
  ]
})";

// The same manifest with every object's keys in another order and 15 written as 15.0.
constexpr char kGoldenReordered[] = R"({
  "experiments": [
    {"sweep": {"alpha": [-10, 5, 15.0]},
     "params": {"z": "0.05:6:20", "x": "-3:3:21"},
     "command": "compare-bounds", "name": "cmp"},
    {"sweep": {"$z": {"step": 0.5, "to": 5, "from": 4}},
     "params": {"region": "point:0,${z}", "family": "inward+", "planar": 2},
     "command": "margin", "name": "margin"}
  ],
  "defaults": {"baseline": 2},
  "format": "vergence.batch/1"
})";

std::vector<std::string> Ids(const Manifest& m) {
  std::vector<std::string> ids;
  for (const Experiment& e : m.experiments) {
    for (const batch::Run& r : e.runs) ids.push_back(r.experiment + "/" + r.id);
  }
  return ids;
}

// The commands these tests name, registered as an app would (the app reads the options
// from its parser); `checked` also gives compare-bounds and stability-map rig their
// options, so that their parameter names are checked (margin's stay unchecked).
CommandRegistry TestCommands(bool checked) {
  const OutputOption json_summary{"json", {}, kSummaryFile}, png{"png", {}, "plot.png"},
      csv{"csv", {}, "data.csv"};
  CommandSpec cmp{"compare-bounds", {"compare-bounds"}, json_summary, {png}, {}, "seed", {}};
  CommandSpec margin{"margin", {"margin"}, json_summary, {}, {}, "seed", {}};
  CommandSpec rig{
      "stability-map rig", {"stability-map", "rig"}, json_summary, {png, csv}, {}, "seed", {}};
  if (checked) {
    cmp.options = CommandOptions{{{"alpha", true},
                                  {"baseline", true},
                                  {"x", true},
                                  {"z", true},
                                  {"threads", true},
                                  {"png", true},
                                  {"json", true}},
                                 {"alpha", "x", "z"}};
    rig.options = CommandOptions{{{"estimate", true}, {"volume", false}, {"seed", true}}, {}};
  }
  CommandRegistry r;
  r.Register(cmp);
  r.Register(margin);
  r.Register(rig);
  return r;
}

ManifestOptions With(const CommandRegistry* commands) {
  ManifestOptions o;
  o.commands = commands;
  return o;
}

// The test commands without option checks.
const ManifestOptions& Unchecked() {
  static const CommandRegistry commands = TestCommands(false);
  static const ManifestOptions o = With(&commands);
  return o;
}

Manifest Parse(const std::string& text, const std::string& file) {
  return ParseManifest(text, file, Unchecked());
}

std::string ErrorOf(const std::string& text, const ManifestOptions& o = Unchecked()) {
  return testing::InputErrorMessage([&] { ParseManifest(text, "m.json", o); });
}

// A manifest may expand to at most ManifestOptions::max_runs runs in all (default
// 100 000): a sweep typo asking for billions is refused before anything is expanded.
TEST(Manifest, RunLimitCountsEveryExperimentAndCanBeRaised) {
  const std::string two =
      R"({"experiments": [
        {"name": "a", "command": "margin", "sweep": {"radius": [1, 2, 3, 4], "seed": [1, 2]}},
        {"name": "b", "command": "margin", "sweep": {"radius": [1, 2, 3], "seed": [1, 2]}}]})";
  ManifestOptions o = Unchecked();
  EXPECT_EQ(ParseManifest(two, "m.json", o).AllRuns().size(), 14u);
  o.max_runs = 14;
  EXPECT_EQ(ParseManifest(two, "m.json", o).AllRuns().size(), 14u);
  o.max_runs = 13;
  EXPECT_NE(ErrorOf(two, o).find("field 'experiments[1]': the manifest expands to more than 13 "
                                 "runs (this experiment: 3 x 2 values, after 8 in the "
                                 "experiments before it); raise the limit with max_runs"),
            std::string::npos)
      << ErrorOf(two, o);
  o.max_runs = 7;
  EXPECT_NE(ErrorOf(two, o).find("field 'experiments[0]': the manifest expands to more than 7 "
                                 "runs (this experiment: 4 x 2 values)"),
            std::string::npos)
      << ErrorOf(two, o);
  // Three ranges of 100 000 values: refused at the second axis, without overflow or
  // expansion, under the default limit.
  const std::string huge = R"({"experiments": [{"name": "a", "command": "margin", "sweep": {
      "radius": {"from": 1, "to": 100000, "step": 1}, "seed": {"from": 1, "to": 100000, "step": 1},
      "samples": {"from": 1, "to": 100000, "step": 1}}}]})";
  EXPECT_NE(ErrorOf(huge).find("more than 100000 runs (this experiment: 100000 x 100000 x ..."),
            std::string::npos)
      << ErrorOf(huge);
  o.max_runs = 0;
  // The library names the parameter (max_runs); the command renders it as its flag.
  EXPECT_NE(ErrorOf(two, o).find("max_runs: must be >= 1"), std::string::npos);
}

TEST(Manifest, GoldenIdsAreStable) {
  const Manifest m = Parse(kGolden, "golden.json");
  const std::vector<std::string> want = {"cmp/18ddc2fe40b3e5db",    "cmp/cd8137cd06cde470",
                                         "cmp/02e32d02ff58fbd5",    "margin/a935baa531515251",
                                         "margin/b87d105188e48c03", "margin/f69ffc2ba6eb48bf"};
  EXPECT_EQ(Ids(m), want);
  // Key order and 15 vs 15.0 do not change any id.
  EXPECT_EQ(Ids(Parse(kGoldenReordered, "reordered.json")), want);
}

TEST(Manifest, IdIsTheHashOfTheCanonicalRun) {
  const Manifest m = Parse(kGolden, "golden.json");
  const batch::Run& r = m.experiments[0].runs[2];
  EXPECT_EQ(r.params, json::parse(R"({"alpha": 15, "baseline": 2, "x": "-3:3:21",
                                      "z": "0.05:6:20"})"));
  EXPECT_EQ(r.id, HexId(Fnv1a64(r.Canonical().dump())));
  // FNV-1a reference values.
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
}

TEST(Manifest, RangesStepInExactDecimals) {
  const Manifest m = Parse(R"({"experiments": [{"name": "g", "command": "margin",
      "params": {"planar": 2, "region": "point:0,6", "family": "inward"},
      "sweep": {"evaluations": {"from": 0.1, "to": 0.5, "step": 0.1},
                "tolerance": {"from": 1, "to": 0, "step": -0.25}}}]})",
                           "r.json");
  std::set<double> ev, tol;
  std::set<std::string> tol_text;
  for (const batch::Run& r : m.experiments[0].runs) {
    ev.insert(r.params["evaluations"].get<double>());
    tol.insert(r.params["tolerance"].get<double>());
    tol_text.insert(r.params["tolerance"].dump());
  }
  EXPECT_EQ(ev, (std::set<double>{0.1, 0.2, 0.3, 0.4, 0.5}));  // 0.3, not 0.30000000000000004
  EXPECT_EQ(tol, (std::set<double>{0, 0.25, 0.5, 0.75, 1}));
  EXPECT_EQ(tol_text, (std::set<std::string>{"0", "0.25", "0.5", "0.75", "1"}));
  EXPECT_EQ(m.experiments[0].runs.size(), 25u);
}

TEST(Manifest, CartesianProductZipsAndDefaults) {
  const Manifest m = Parse(R"({"defaults": {"baseline": 3, "threads": 1},
    "experiments": [{"name": "c", "command": "compare-bounds",
      "params": {"baseline": 2},
      "sweep": {"x": ["-3:3:11", "-2:2:11"]},
      "zip": {"alpha": [5, 10, 15], "z": ["0.1:6:10", "0.2:6:10", "0.3:6:10"]}}]})",
                           "z.json");
  const Experiment& e = m.experiments[0];
  ASSERT_EQ(e.runs.size(), 6u);
  EXPECT_EQ(e.swept, (std::vector<std::string>{"alpha", "x", "z"}));
  std::set<std::pair<std::string, int>> seen;
  for (const batch::Run& r : e.runs) {
    EXPECT_EQ(r.params["baseline"], 2);  // params override defaults
    EXPECT_EQ(r.params["threads"], 1);   // defaults fill in
    const int alpha = r.params["alpha"].get<int>();
    const std::string z = r.params["z"].get<std::string>();
    EXPECT_EQ(z, alpha == 5 ? "0.1:6:10" : alpha == 10 ? "0.2:6:10" : "0.3:6:10");  // zipped
    seen.insert({r.params["x"].get<std::string>(), alpha});
  }
  EXPECT_EQ(seen.size(), 6u);  // every x with every (alpha, z)
  // Expansion order: the first axis (sweep) slowest.
  EXPECT_EQ(e.runs[0].params["x"], "-3:3:11");
  EXPECT_EQ(e.runs[1].params["alpha"], 10);
}

TEST(Manifest, DerivedSeedsAreDeterministicAndDistinct) {
  const std::string text = R"({"seed": 7, "experiments": [{"name": "s", "command": "margin",
      "params": {"planar": 2, "region": "point:0,6", "family": "inward", "algorithm": "isres"},
      "seeds": {"replicates": 4}}]})";
  const Manifest a = Parse(text, "s.json"), b = Parse(text, "s.json");
  ASSERT_EQ(a.experiments[0].runs.size(), 4u);
  std::set<int64_t> seeds;
  for (size_t i = 0; i < 4; ++i) {
    const batch::Run& r = a.experiments[0].runs[i];
    EXPECT_EQ(r.params["$replicate"], static_cast<int>(i));
    const int64_t s = r.params["seed"].get<int64_t>();
    EXPECT_GE(s, 0);
    EXPECT_LT(s, int64_t{1} << 31);
    EXPECT_EQ(s, b.experiments[0].runs[i].params["seed"].get<int64_t>());
    seeds.insert(s);
  }
  EXPECT_EQ(seeds.size(), 4u);
  // Another base seed gives other seeds.
  std::string other = text;
  other.replace(other.find("\"seed\": 7"), 9, "\"seed\": 8");
  EXPECT_NE(Parse(other, "s.json").experiments[0].runs[0].params["seed"],
            a.experiments[0].runs[0].params["seed"]);
  EXPECT_EQ(a.experiments[0].swept, (std::vector<std::string>{"$replicate", "seed"}));
}

TEST(Manifest, CommandLineIsBuiltFromParameters) {
  const Manifest m = Parse(R"({"experiments": [{"name": "r",
      "command": "stability-map rig", "outputs": ["png"],
      "params": {"estimate": "rig.json", "perturb": "inward=${a}", "theta": [15, -15],
                 "volume": true, "quiet": false, "gain": 0.5, "note": "${run_dir}/n.json"},
      "sweep": {"$a": [2]}}]})",
                           "c.json");
  const std::vector<std::string> args = BuildArgs(m.experiments[0].runs[0], "out/r/x");
  EXPECT_EQ(args, (std::vector<std::string>{
                      "stability-map", "rig", "--estimate=rig.json", "--gain=0.5",
                      "--note=out/r/x/n.json", "--perturb=inward=2", "--theta=15,-15", "--volume",
                      "--json=out/r/x/summary.json", "--png=out/r/x/plot.png"}));
}

TEST(Manifest, ErrorsNameTheirJsonPath) {
  const std::string head = R"({"experiments": [{"name": "a", "command": "compare-bounds",
      "params": {"x": "-3:3:11", "z": "0.1:6:10"}, "sweep": {"alpha": [5]}}, )";
  struct Case {
    std::string text, want;
  };
  const std::vector<Case> cases = {
      {R"({"experiment": []})", "field 'experiment': unknown key"},
      {head + R"({"name": "b", "command": "compare-bounds", "swep": {}}]})",
       "field 'experiments[1].swep': unknown key"},
      {head + R"({"name": "b", "command": "compare-bounds", "sweep": {"alpha": 5}}]})",
       "field 'experiments[1].sweep.alpha': bad type"},
      {head + R"({"name": "b", "command": "compare-bounds", "sweep": {"alpha": []}}]})",
       "field 'experiments[1].sweep.alpha': empty sweep"},
      {head + R"({"name": "b", "command": "margin",
                  "sweep": {"radius": {"from": 1, "to": 0, "step": 0.5}}}]})",
       "field 'experiments[1].sweep.radius': empty sweep"},
      {head + R"({"name": "b", "command": "render"}]})",
       "field 'experiments[1].command': unknown command 'render'"},
      {head + R"({"name": "b", "command": "compare-bounds", "params": {"alpha": null}}]})",
       "field 'experiments[1].params.alpha': bad type"},
      {head + R"({"name": "a", "command": "margin"}]})",
       "field 'experiments[1].name': two experiments are named 'a'"},
      {head + R"({"name": "b", "command": "margin", "params": {"json": "x.json"}}]})",
       "field 'experiments[1].params.json': --json is set by the batch"},
      {head + R"({"name": "b", "command": "margin", "params": {"region": "p:${nope}"}}]})",
       "field 'experiments[1].params.region': '${nope}' names no variable"},
      {head + R"({"name": "b", "command": "margin",
                  "zip": {"radius": [1, 2], "seed": [1, 2, 3]}}]})",
       "field 'experiments[1].zip': zipped lists have different lengths (radius: 2, seed: 3)"},
      {head + R"({"name": "b", "command": "margin", "expect": {"largest_radius": ">= x"}}]})",
       "field 'experiments[1].expect.largest_radius': expected a finite number"},
      {head + R"({"name": "b", "command": "margin", "outputs": ["png"]}]})",
       "field 'experiments[1].outputs[0]': 'margin' writes no png"},
      {head + R"({"name": "b", "command": "margin", "params": {"radius": 1},
                  "sweep": {"radius": [1, 2]}}]})",
       "field 'experiments[1].sweep.radius': 'radius' is also set in experiments[1].params.radius"},
      {"{\n\"experiments\": [\n}", "m.json:3: not valid JSON"},
      {R"({"experiments": [], "experiments": []})", "field 'experiments': duplicate key"},
  };
  for (const Case& c : cases) {
    const std::string err = ErrorOf(c.text);
    EXPECT_NE(err.find(c.want), std::string::npos) << "got: " << err << "\nwant: " << c.want;
    EXPECT_EQ(err.rfind("m.json", 0), 0u) << err;
  }
  // With the command line's options: unknown options, flags, required options.
  const CommandRegistry checked = TestCommands(true);
  const ManifestOptions o = With(&checked);
  EXPECT_NE(ErrorOf(head + R"({"name": "b", "command": "compare-bounds",
      "params": {"x": "-3:3:11", "z": "0.1:6:10", "alfa": 5}}]})",
                    o)
                .find("field 'experiments[1].params.alfa': unknown parameter: "
                      "'compare-bounds' has no option --alfa"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + R"({"name": "b", "command": "compare-bounds",
      "params": {"x": "-3:3:11", "z": "0.1:6:10"}}]})",
                    o)
                .find("field 'experiments[1]': missing parameter 'alpha'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + R"({"name": "b", "command": "stability-map rig",
      "params": {"estimate": "e.json", "volume": 1}}]})",
                    o)
                .find("field 'experiments[1].params.volume': --volume is a flag"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"defaults": {"alfa": 1}, "experiments": [{"name": "a",
      "command": "compare-bounds", "params": {"x": "-3:3:11", "z": "0.1:6:10", "alpha": 5}}]})",
                    o)
                .find("field 'defaults.alfa': unknown parameter"),
            std::string::npos);
  EXPECT_EQ(ErrorOf(head + "{\"name\": \"b\", \"command\": \"compare-bounds\", \"params\": "
                           "{\"alpha\": 1, \"x\": \"-3:3:11\", \"z\": \"0.1:6:10\"}}]}",
                    o),
            "(no error)");
}

TEST(Manifest, CommandsComeFromTheRegistry) {
  // Everything the batch says about a command comes from its spec: a command whose result
  // goes through an option with a short alias and that has no seed option, and one with
  // a summary and two outputs.
  CommandRegistry r;
  r.Register(
      {"log", {"simulate", "log"}, {}, {}, OutputOption{"output", {"o"}, "log.csv"}, "", {}});
  r.Register({"map",
              {"map"},
              OutputOption{"json", {}, kSummaryFile},
              {{"svg", {}, "plot.svg"}, {"png", {}, "plot.png"}},
              {},
              "seed",
              {}});
  EXPECT_THROW(r.Register({"map", {"map"}, {}, {}, {}, "", {}}), std::logic_error);
  EXPECT_EQ(r.Find("nope"), nullptr);
  EXPECT_EQ(r.OutputNames(), (std::vector<std::string>{"svg", "png"}));
  const ManifestOptions o = With(&r);
  const Manifest m = ParseManifest(R"({"experiments": [
      {"name": "a", "command": "log", "params": {"n": 3}},
      {"name": "b", "command": "map", "outputs": ["png", "svg"], "seeds": {}}]})",
                                   "r.json", o);
  EXPECT_EQ(BuildArgs(m.experiments[0].runs[0], "d"),
            (std::vector<std::string>{"simulate", "log", "--n=3", "--output=d/log.csv"}));
  const batch::Run& b = m.experiments[1].runs[0];
  EXPECT_EQ(b.outputs, (std::vector<std::string>{"png", "svg"}));
  EXPECT_EQ(BuildArgs(b, "d"), (std::vector<std::string>{"map", "--seed=" + b.params["seed"].dump(),
                                                         "--json=d/summary.json",
                                                         "--png=d/plot.png", "--svg=d/plot.svg"}));
  const std::string head = R"({"experiments": [{"name": "a", "command": )";
  struct Case {
    std::string text, want;
  };
  const std::vector<Case> cases = {
      {R"("log", "params": {"o": "x"}}]})",
       "field 'experiments[0].params.o': --o is set by the batch"},
      {R"("log", "params": {"output": "x"}}]})",
       "field 'experiments[0].params.output': --output is set by the batch"},
      {R"("log", "outputs": ["pdf"]}]})",
       "field 'experiments[0].outputs[0]': unknown output 'pdf' (svg, png)"},
      {R"("log", "outputs": ["png"]}]})", "field 'experiments[0].outputs[0]': 'log' writes no png"},
      {R"("log", "outputs": "png"}]})", "expected a list like [\"svg\", \"png\"], got a string"},
      {R"("log", "seeds": {}}]})", "field 'experiments[0].seeds': 'log' has no seed option"},
      {R"("grid"}]})", "field 'experiments[0].command': unknown command 'grid' (known: log, map)"},
  };
  for (const Case& c : cases) {
    const std::string err = ErrorOf(head + c.text, o);
    EXPECT_NE(err.find(c.want), std::string::npos) << "got: " << err << "\nwant: " << c.want;
  }
}

TEST(Manifest, DeferredCommandsLoadOnFirstUse) {
  // A deferred command (its parser in a library loaded on first use) is known by name and
  // outputs at once; the first Find of any deferred one calls the loader, once, which
  // registers them all; a manifest that names only the others never loads it.
  CommandRegistry r;
  int loads = 0;
  r.Register({"map", {"map"}, OutputOption{"json", {}, kSummaryFile}, {}, {}, "seed", {}});
  auto load = [&r, &loads] {
    ++loads;
    r.Register({"cal", {"cal"}, {}, {}, OutputOption{"output", {}, "rig.json"}, "", {}});
    r.Register({"plot", {"plot"}, {}, {{"png", {}, "plot.png"}}, {}, "", {}});
  };
  r.Defer("cal", {}, load);
  r.Defer("plot", {"png"}, load);
  EXPECT_THROW(r.Defer("map", {}, load), std::logic_error);
  EXPECT_EQ(r.Names(), (std::vector<std::string>{"map", "cal", "plot"}));
  EXPECT_EQ(r.OutputNames(), (std::vector<std::string>{"png"}));
  const ManifestOptions o = With(&r);
  ParseManifest(R"({"experiments": [{"name": "a", "command": "map"}]})", "m.json", o);
  const std::string err = ErrorOf(R"({"experiments": [{"name": "a", "command": "cla"}]})", o);
  EXPECT_NE(err.find("unknown command 'cla' (known: map, cal, plot); did you mean 'cal'?"),
            std::string::npos)
      << err;
  EXPECT_EQ(loads, 0);
  const Manifest m =
      ParseManifest(R"({"experiments": [{"name": "a", "command": "plot", "outputs": ["png"]},
                                        {"name": "b", "command": "cal"}]})",
                    "m.json", o);
  EXPECT_EQ(loads, 1);
  EXPECT_EQ(BuildArgs(m.experiments[0].runs[0], "d"),
            (std::vector<std::string>{"plot", "--png=d/plot.png"}));
  EXPECT_EQ(BuildArgs(m.experiments[1].runs[0], "d"),
            (std::vector<std::string>{"cal", "--output=d/rig.json"}));
  EXPECT_THROW(r.Register({"cal", {"cal"}, {}, {}, {}, "", {}}), std::logic_error);
  // A loader that leaves a deferred command unregistered is a bug, not a missing command.
  CommandRegistry broken;
  broken.Defer("cal", {}, [] {});
  EXPECT_THROW(broken.Find("cal"), std::logic_error);
}

// The start order: longest expected first, an unknown run counted as the median of the known
// ones (known first on a tie), the given order when nothing is known or on equal estimates.
TEST(StartOrder, LongestExpectedFirstUnknownAsTheMedian) {
  using V = std::vector<size_t>;
  EXPECT_EQ(StartOrder({}), V{});
  EXPECT_EQ(StartOrder({-1, -1, -1}), (V{0, 1, 2}));
  // One hint (0.8 s) among unknown runs: the hinted run first, then the rest in order.
  EXPECT_EQ(StartOrder({-1, -1, 0.8, -1}), (V{2, 0, 1, 3}));
  // Known 3, 1, 2 (median 2): 3 first, then 2 (known, ties the unknown), the unknown, then 1.
  EXPECT_EQ(StartOrder({1, -1, 3, 2}), (V{2, 3, 1, 0}));
  // Even count: the median is the mean of the middle two (1.5), above the known 1.
  EXPECT_EQ(StartOrder({1, 2, -1}), (V{1, 2, 0}));
  // Equal estimates keep the given order.
  EXPECT_EQ(StartOrder({0.5, 0.5, 0.5}), (V{0, 1, 2}));
}

// expected_seconds is parsed per experiment into its runs, and checked.
TEST(Manifest, ExpectedSecondsIsAHintPerExperiment) {
  const Manifest m = Parse(R"({"experiments": [
      {"name": "a", "command": "compare-bounds", "expected_seconds": 2.5,
       "params": {"x": "-3:3:11", "z": "0.1:6:10"}, "sweep": {"alpha": [5, 10]}},
      {"name": "b", "command": "compare-bounds",
       "params": {"x": "-3:3:11", "z": "0.1:6:10", "alpha": 5}}]})",
                           "m.json");
  for (const batch::Run& r : m.experiments[0].runs) EXPECT_EQ(r.expected_seconds, 2.5);
  EXPECT_EQ(m.experiments[1].runs.at(0).expected_seconds, 0);
  for (const char* bad : {"0", "-1", "\"fast\"", "[1]"}) {
    const std::string err = ErrorOf(std::string(R"({"experiments": [{"name": "a",
        "command": "compare-bounds", "params": {"x": "-3:3:11", "z": "0.1:6:10", "alpha": 5},
        "expected_seconds": )") + bad +
                                    "}]}");
    EXPECT_NE(err.find("field 'experiments[0].expected_seconds': expected a number of seconds > 0"),
              std::string::npos)
        << bad << ": " << err;
  }
}

TEST(Shard, PartitionsAndBalances) {
  const Manifest m = Parse(R"({"experiments": [{"name": "g", "command": "margin",
      "params": {"planar": 2, "region": "point:0,6", "family": "inward"},
      "sweep": {"radius": {"from": 1, "to": 10, "step": 1}}}]})",
                           "s.json");
  const std::vector<const batch::Run*> all = m.AllRuns();
  ASSERT_EQ(all.size(), 10u);
  for (size_t i = 1; i < all.size(); ++i) EXPECT_LT(all[i - 1]->id, all[i]->id);
  std::set<const batch::Run*> union_;
  for (int i = 1; i <= 3; ++i) {
    const std::vector<const batch::Run*> s = SelectShard(all, Shard{i, 3});
    EXPECT_TRUE(s.size() == 3u || s.size() == 4u);
    for (const batch::Run* r : s) EXPECT_TRUE(union_.insert(r).second) << "run in two shards";
    EXPECT_EQ(SelectShard(all, Shard{i, 3}), s);  // deterministic
  }
  EXPECT_EQ(union_.size(), all.size());
  EXPECT_EQ(SelectShard(all, Shard{1, 1}), all);
}

TEST(Shard, ParsesSpecsAndSlurmArrays) {
  EXPECT_EQ(ParseShard("2/3").index, 2);
  EXPECT_EQ(ParseShard("2/3").count, 3);
  EXPECT_THROW(ParseShard("0/3"), InputError);
  EXPECT_THROW(ParseShard("4/3"), InputError);
  EXPECT_THROW(ParseShard("x"), InputError);
  // A long beyond int wrapped to a valid shard (4294967297 -> 1).
  EXPECT_THROW(ParseShard("4294967297/4294967298"), InputError);
  EXPECT_THROW(ParseShard("1/99999999999999999999"), InputError);
  auto env = [](std::map<std::string, std::string> vars) {
    return [vars](const char* n) -> const char* {
      const auto it = vars.find(n);
      return it == vars.end() ? nullptr : it->second.c_str();
    };
  };
  EXPECT_FALSE(ShardFromSlurm(env({})).has_value());
  Shard s = *ShardFromSlurm(env({{"SLURM_ARRAY_TASK_ID", "0"},
                                 {"SLURM_ARRAY_TASK_MIN", "0"},
                                 {"SLURM_ARRAY_TASK_MAX", "2"},
                                 {"SLURM_ARRAY_TASK_COUNT", "3"}}));
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 3);
  s = *ShardFromSlurm(env({{"SLURM_ARRAY_TASK_ID", "5"},
                           {"SLURM_ARRAY_TASK_MIN", "1"},
                           {"SLURM_ARRAY_TASK_MAX", "5"}}));
  EXPECT_EQ(s.index, 5);
  EXPECT_EQ(s.count, 5);
  s = *ShardFromSlurm(env({{"SLURM_ARRAY_TASK_ID", "3"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}));
  EXPECT_EQ(s.index, 4);
  EXPECT_EQ(s.count, 4);
  s = *ShardFromSlurm(env({{"SLURM_ARRAY_TASK_ID", "4"},
                           {"SLURM_ARRAY_TASK_MIN", "0"},
                           {"SLURM_ARRAY_TASK_MAX", "6"},
                           {"SLURM_ARRAY_TASK_STEP", "2"}}));
  EXPECT_EQ(s.index, 3);
  EXPECT_EQ(s.count, 4);
  EXPECT_THROW(ShardFromSlurm(env({{"SLURM_ARRAY_TASK_ID", "7"},
                                   {"SLURM_ARRAY_TASK_MIN", "0"},
                                   {"SLURM_ARRAY_TASK_MAX", "2"}})),
               InputError);
  EXPECT_THROW(ShardFromSlurm(env({{"SLURM_ARRAY_TASK_ID", "1"}})), InputError);
}

TEST(Results, ExpectationsFailWhenTheyShould) {
  const Manifest m = Parse(R"({"experiments": [{"name": "c", "command": "compare-bounds",
      "params": {"x": "-3:3:11", "z": "0.1:6:10"}, "sweep": {"alpha": [5, 10, 15, 20]},
      "expect": {"agreement": ">= 0.999", "converged": true, "n": ["> 1", "<= 3"]}}]})",
                           "e.json");
  const Experiment& e = m.experiments[0];
  Records rec;
  auto ok = [](json metrics) {
    RunRecord r;
    r.status = "ok";
    r.metrics = std::move(metrics);
    return r;
  };
  rec[RunKey(e.runs[0])] = ok({{"agreement", 1.0}, {"converged", true}, {"n", 2}});
  rec[RunKey(e.runs[1])] = ok({{"agreement", 0.998}, {"converged", false}, {"n", 3}});
  rec[RunKey(e.runs[2])] = ok({{"agreement", 0.9995}, {"n", 4}});  // no "converged"
  // runs[3] has no record.
  int checked = 0;
  const std::vector<ExpectationFailure> f = CheckExpectations(m, m.AllRuns(), rec, &checked);
  EXPECT_EQ(checked, 12);
  std::set<std::string> msgs;
  for (const ExpectationFailure& x : f) msgs.insert(x.Message());
  const std::string id1 = e.runs[1].id, id2 = e.runs[2].id, id3 = e.runs[3].id;
  EXPECT_EQ(msgs, (std::set<std::string>{
                      "c/" + id1 + " (alpha=10): agreement = 0.998 fails >= 0.999",
                      "c/" + id1 + " (alpha=10): converged = false fails true",
                      "c/" + id2 + " (alpha=15): converged (not in the run's summary) fails true",
                      "c/" + id2 + " (alpha=15): n = 4 fails <= 3",
                      "c/" + id3 + " (alpha=20): no metrics to check, the run has no result",
                  }));
}

TEST(Results, MetricsFlattenAndTimingStaysOutOfTheCsv) {
  const json summary = json::parse(R"({"points": 961, "stable_fraction": 0.5, "format": "x",
      "compute_seconds": 0.01, "points_per_second": 1e6, "ok": true,
      "sampled": {"stable_fraction": 0.25, "classify_seconds": 0.1, "deep": {"a": 1}},
      "eigenvalues": [[1, 0]]})");
  const json flat = FlattenMetrics(summary);
  EXPECT_EQ(flat, json::parse(R"({"points": 961, "stable_fraction": 0.5, "compute_seconds": 0.01,
      "points_per_second": 1e6, "ok": true, "sampled.stable_fraction": 0.25,
      "sampled.classify_seconds": 0.1})"));
  EXPECT_TRUE(IsTimingMetric("compute_seconds"));
  EXPECT_TRUE(IsTimingMetric("sampled.classify_points_per_second"));
  EXPECT_TRUE(IsTimingMetric("seconds"));
  EXPECT_FALSE(IsTimingMetric("stable_fraction"));

  const Manifest m = Parse(R"({"experiments": [{"name": "c", "command": "margin",
      "params": {"planar": 2, "region": "point:0,6", "family": "inward"},
      "sweep": {"seed": [1, 2]}}]})",
                           "e.json");
  Records rec;
  RunRecord r;
  r.status = "ok";
  r.seconds = 1.5;
  r.metrics = {{"seed", 1}, {"largest_radius", 9.5}, {"seconds", 0.2}};
  rec[RunKey(m.experiments[0].runs[0])] = r;
  const std::vector<const batch::Run*> runs = m.AllRuns();
  const std::string csv = ResultsCsv(m, runs, rec);
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header, "experiment,id,status,seed,largest_radius,summary.seed,error,seconds");
  const batch::Run* with = runs[0]->params["seed"] == 1 ? runs[0] : runs[1];
  const batch::Run* without = with == runs[0] ? runs[1] : runs[0];
  EXPECT_NE(csv.find("c," + with->id + ",ok,1,9.5,1,,1.500\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("c," + without->id + ",missing,2,,,,\n"), std::string::npos) << csv;
}

}  // namespace
}  // namespace vergence::batch
