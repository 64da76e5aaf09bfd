// What the command line says about words it does not know (an unknown command, option or
// enumerated value gets the nearest known ones suggested, exit 2), and the completion
// scripts of `vergence completion bash|zsh`, run by bash and zsh themselves and checked
// against the commands and options that `--help` lists.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.h"

namespace {

namespace fs = std::filesystem;

using vergence::testing::Quote;
using vergence::testing::Result;
using vergence::testing::Spit;

class Words : public vergence::testing::CliTest {
 protected:
  // Runs ARGS and expects exit 2 with `message` on stderr and no other error line (in
  // particular not CLI11's "is required" for options the user had not got to yet).
  void ExpectRefused(const std::string& args, const std::string& message) {
    const Result r = Run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\nstderr: " << r.err;
    EXPECT_EQ(r.err.find("required"), std::string::npos) << args << "\nstderr: " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
};

TEST_F(Words, UnknownCommandsSuggestTheNearest) {
  ExpectRefused("stabilty-map", "unknown command 'stabilty-map'; did you mean 'stability-map'?");
  ExpectRefused("gain-bound --planar 1", "did you mean 'gain-bounds'?");
  ExpectRefused("stability-map plannar --baseline 1",
                "unknown command 'plannar' for 'vergence stability-map'; did you mean 'planar'?");
  // Nothing near: no suggestion, but the list of commands.
  const Result r = Run("frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown command 'frobnicate'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stability-map"), std::string::npos) << r.err;
}

TEST_F(Words, UnknownOptionsSuggestTheNearestOfThatCommand) {
  ExpectRefused("stability-map planar --baseline 1 --thetta 5",
                "unknown option '--thetta' for 'vergence stability-map planar'; did you mean "
                "'--theta'?");
  ExpectRefused("stability-map rig --estimat " + Rig(), "did you mean '--estimate'?");
  // An option of another command is unknown here, with the same spelling rules.
  ExpectRefused("compare-bounds --estimate " + Rig(), "unknown option '--estimate'");
  // Values that look like options are values: a negative grid bound is not an option.
  const Result ok = Run("stability-map planar --baseline 1 --theta 5,5 --x -0.5:0.5:5 --z 1:2:3");
  EXPECT_EQ(ok.code, 0) << ok.err;
}

TEST_F(Words, EnumeratedValuesSuggestTheNearest) {
  ExpectRefused("stability-map rig --model sampeld",
                "--model: expected continuous or sampled, got 'sampeld'; did you mean "
                "'sampled'?");
  ExpectRefused("stability-map rig --projection drop9",
                "--projection: expected drop1, drop2, drop3, drop4, position or full, got "
                "'drop9'; did you mean");
  ExpectRefused("stability-map rig --plane zx", "--plane: expected xz, xy or yz, got 'zx'");
  ExpectRefused("calibrate --loss hubr", "did you mean 'huber'?");
  ExpectRefused("margin --algorithm isers", "did you mean 'isres'?");
  ExpectRefused("servo --robot idael", "did you mean 'ideal'?");
  ExpectRefused("completion bahs", "did you mean 'bash'?");
  // Values given inside a specification are suggested by the library's parsers.
  const Result family = Run("margin --planar 1 --region point:0,1 --family inwrad=1");
  EXPECT_EQ(family.code, 2);
  EXPECT_NE(family.err.find("did you mean 'inward'"), std::string::npos) << family.err;
  const Result param = Run("stability-map rig --estimate " + Rig() +
                           " --perturb left.yaww=1 --plane xz --at 0 --x -1:1:3 --z 1:2:3");
  EXPECT_EQ(param.code, 2);
  EXPECT_NE(param.err.find("did you mean 'yaw'"), std::string::npos) << param.err;
  const Result camera = Run("stability-map rig --estimate " + Rig() +
                            " --perturb lefft.yaw=1 --plane xz --at 0 --x -1:1:3 --z 1:2:3");
  EXPECT_EQ(camera.code, 2);
  EXPECT_NE(camera.err.find("did you mean 'left'"), std::string::npos) << camera.err;
}

TEST_F(Words, ManifestsSuggestCommandsOptionsAndKeys) {
  // {command, parameter name, key of the experiment} -> the suggestion expected.
  const std::vector<std::array<std::string, 4>> cases = {
      {"stabilty-map planar", "baseline", "params", "did you mean 'stability-map planar'"},
      {"stability-map planar", "baselin", "params", "did you mean 'baseline'"},
      {"stability-map planar", "baseline", "parms", "did you mean 'params'"},
  };
  for (const auto& [command, parameter, key, expected] : cases) {
    const std::string manifest = Write(
        "m.json", R"({"format": "vergence.batch/1", "experiments": [{"name": "a", "command": ")" +
                      command + R"(", ")" + key + R"(": {")" + parameter +
                      R"(": 1, "theta": "5,5", "x": "-1:1:3", "z": "1:2:3"}}]})");
    const Result r = Run("batch --dry-run " + manifest + " --out " + Out("b"));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
  }
}

// Commands and options as CLI11's own --help lists them (an independent listing of the
// same tree: the completion script is generated by other code).
struct HelpListing {
  std::vector<std::string> subcommands, options;
};

HelpListing ParseHelp(const std::string& help) {
  HelpListing h;
  std::istringstream in(help);
  std::string line, section;
  const std::regex sub(R"(^  ([a-z][a-z0-9-]*)(\s|$))");
  const std::regex opt(R"(^  (-[^ ]+))");
  std::smatch m;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != ' ') section = line;
    if (section.rfind("Subcommands", 0) == 0 && std::regex_search(line, m, sub)) {
      h.subcommands.push_back(m[1]);
    }
    if (section.rfind("Options", 0) == 0 && std::regex_search(line, m, opt)) {
      std::stringstream names(m[1].str());
      std::string name;
      while (std::getline(names, name, ',')) h.options.push_back(name);
    }
  }
  return h;
}

class Completion : public vergence::testing::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    for (const char* shell : {"bash", "zsh"}) {
      const Result r = Run(std::string("completion ") + shell);
      ASSERT_EQ(r.code, 0) << r.err;
      Spit(dir_ / (std::string("completion.") + shell), r.out);
    }
    // zsh's completion system needs an interactive shell; these stand-ins record what
    // the script offers (each _describe entry's name, compadd's words, "<files>").
    Spit(dir_ / "harness.zsh",
         "_describe() { local -a entries; entries=(\"${(@P)${@[-1]}}\");\n"
         "  local e; for e in $entries; do print -r -- \"${${e%%:[^\\\\]*}//\\\\:/:}\"; done }\n"
         "compadd() { [[ $1 == -a ]] && print -rl -- \"${(@P)2}\" }\n"
         "_files() { print -r -- '<files>' }\n"
         "compdef() { : }\n"
         "source ./completion.zsh\n"
         "words=(\"$@\"); CURRENT=$#\n"
         "_vergence\n");
    Spit(dir_ / "harness.bash",
         "source ./completion.bash\n"
         "COMP_WORDS=(\"$@\"); COMP_CWORD=$(( $# - 1 )); COMPREPLY=()\n"
         "_vergence\n"
         "printf '%s\\n' \"${COMPREPLY[@]}\"\n");
  }

  // What `shell` offers for the words typed so far (the last one is being completed).
  std::set<std::string> Offers(const std::string& shell, const std::vector<std::string>& words) {
    std::string cmd = shell + " ./harness." + shell;
    for (const std::string& w : words) cmd += " " + Quote(w);
    const Result r = vergence::testing::Shell(cmd, dir_, dir_);
    EXPECT_EQ(r.code, 0) << cmd << "\n" << r.err;
    std::set<std::string> out;
    std::istringstream in(r.out);
    for (std::string line; std::getline(in, line);) {
      if (!line.empty()) out.insert(line);
    }
    return out;
  }

  const HelpListing& Help(const std::string& path) {
    auto it = help_.find(path);
    if (it == help_.end()) {
      const Result r = Run(path + " --help");
      EXPECT_EQ(r.code, 0) << path;
      it = help_.emplace(path, ParseHelp(r.out)).first;
    }
    return it->second;
  }

  std::map<std::string, HelpListing> help_;
};

TEST_F(Completion, ListsEveryCommandAndEveryOptionThatHelpLists) {
  const HelpListing root = Help("");
  ASSERT_GE(root.subcommands.size(), 12u);
  EXPECT_NE(std::find(root.subcommands.begin(), root.subcommands.end(), "completion"),
            root.subcommands.end());
  // Every command path, from the help of each level.
  std::vector<std::string> paths;
  for (const std::string& c : root.subcommands) {
    paths.push_back(c);
    for (const std::string& s : Help(c).subcommands) paths.push_back(c + " " + s);
  }
  ASSERT_GE(paths.size(), root.subcommands.size() + 2);  // stability-map planar and rig
  for (const char* shell : {"bash", "zsh"}) {
    SCOPED_TRACE(shell);
    const std::set<std::string> top = Offers(shell, {"vergence", ""});
    EXPECT_EQ(top, std::set<std::string>(root.subcommands.begin(), root.subcommands.end()));
    for (const std::string& path : paths) {
      SCOPED_TRACE(path);
      std::vector<std::string> words = {"vergence"};
      std::istringstream in(path);
      for (std::string w; in >> w;) words.push_back(w);
      const HelpListing h = Help(path);
      if (!h.subcommands.empty()) {
        words.push_back("");
        EXPECT_EQ(Offers(shell, words),
                  std::set<std::string>(h.subcommands.begin(), h.subcommands.end()));
        words.pop_back();
      }
      words.push_back("-");
      EXPECT_EQ(Offers(shell, words), std::set<std::string>(h.options.begin(), h.options.end()));
    }
  }
}

TEST_F(Completion, OffersTheValuesOfEnumeratedOptionsAndFilesForOthers) {
  for (const char* shell : {"bash", "zsh"}) {
    SCOPED_TRACE(shell);
    const bool bash = std::string(shell) == "bash";
    EXPECT_EQ(Offers(shell, {"vergence", "stability-map", "rig", "--model", ""}),
              (std::set<std::string>{"continuous", "sampled"}));
    // bash filters by the prefix itself; zsh's compadd does that after the script.
    const std::set<std::string> drops =
        Offers(shell, {"vergence", "margin", "--projection", bash ? "dr" : ""});
    EXPECT_TRUE(drops.count("drop1") && drops.count("drop4")) << *drops.begin();
    EXPECT_EQ(drops.count("full"), bash ? 0u : 1u);
    EXPECT_EQ(Offers(shell, {"vergence", "completion", ""}),
              (std::set<std::string>{"bash", "zsh"}));
    const std::set<std::string> file = Offers(
        shell, {"vergence", "stability-map", "rig", "--estimate", bash ? "completion.b" : ""});
    EXPECT_EQ(file,
              bash ? std::set<std::string>{"completion.bash"} : std::set<std::string>{"<files>"});
    // Options after a value, further along the line.
    const std::set<std::string> later = Offers(
        shell, {"vergence", "stability-map", "rig", "--estimate", "x.json", bash ? "--mo" : "-"});
    EXPECT_EQ(later.count("--model"), 1u);
  }
}

}  // namespace
