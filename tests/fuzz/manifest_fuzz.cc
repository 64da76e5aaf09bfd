// Fuzz target: batch manifests (batch::ParseManifest): sweeps, zips, ranges, ${var}
// substitution, seeds, expectations, outputs, against a registry with the commands the
// paper's manifest names (options unchecked) and one command whose options are checked
// ("stability-map planar"). At most 2000 runs (the limit is tested by the unit tests; a
// small one keeps each input fast). Round trip: the manifest as parsed (Manifest::json),
// dumped and parsed again, expands to the same runs: the same ids, commands, parameters,
// outputs and timeouts in the same order, and BuildArgs gives the same command lines.
#include "fuzz_common.h"
#include "vergence/batch/manifest.h"
#include "vergence/util/grid.h"

namespace {

using namespace vergence::batch;

const ManifestOptions& Options() {
  static const CommandRegistry registry = [] {
    const OutputOption summary{"json", {}, kSummaryFile}, png{"png", {}, "plot.png"},
        csv{"csv", {"c"}, "data.csv"};
    CommandRegistry r;
    for (const char* name : {"compare-bounds", "gain-bounds planar", "margin", "servo",
                             "stability-map rig", "validate"}) {
      CommandSpec spec;
      spec.name = name;
      for (const std::string& w : vergence::Split(name, ' ')) spec.words.push_back(w);
      spec.summary = summary;
      spec.outputs = {png, csv};
      spec.seed_option = "seed";
      r.Register(spec);
    }
    CommandSpec checked{
        "stability-map planar", {"stability-map", "planar"}, summary, {png}, std::nullopt, "",
        CommandOptions{}};
    checked.options->takes_value = {{"baseline", true}, {"theta", true}, {"x", true},
                                    {"z", true},        {"model", true}, {"seed", true},
                                    {"quiet", false},   {"json", true},  {"png", true}};
    checked.options->required = {"x", "z"};
    r.Register(checked);
    return r;
  }();
  static const ManifestOptions options = [] {
    ManifestOptions o;
    o.commands = &registry;
    o.max_runs = 2000;
    return o;
  }();
  return options;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = vergence::fuzz::Text(data, size);
  vergence::fuzz::RunParser([&] {
    const Manifest m = ParseManifest(text, "fuzz.json", Options());
    const std::vector<const Run*> runs = m.AllRuns();
    FUZZ_CHECK(runs.size() <= 2000, "more runs than the limit");
    Manifest again;
    try {
      again = ParseManifest(m.json.dump(), "rewritten.json", Options());
    } catch (const vergence::InputError& e) {
      FUZZ_CHECK(false, std::string("the parsed manifest is rejected: ") + e.what() + "\n" +
                            m.json.dump());
    }
    const std::vector<const Run*> runs2 = again.AllRuns();
    FUZZ_CHECK(runs2.size() == runs.size(), "run count changed");
    for (size_t i = 0; i < runs.size(); ++i) {
      const Run& a = *runs[i];
      const Run& b = *runs2[i];
      FUZZ_CHECK(a.id == b.id && a.command == b.command && a.params == b.params &&
                     a.outputs == b.outputs && a.timeout == b.timeout &&
                     a.expected_seconds == b.expected_seconds && a.experiment == b.experiment,
                 "run " + a.id + " changed in the round trip");
      FUZZ_CHECK(a.id.size() == 16, "run id " + a.id);
      FUZZ_CHECK(BuildArgs(a, "out/" + a.id) == BuildArgs(b, "out/" + a.id), "command line");
    }
  });
  return 0;
}
