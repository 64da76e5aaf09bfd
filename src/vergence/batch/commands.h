// The commands a batch can run, as the app registers them: the words on the command
// line, the options each accepts (read from the app's own parser), and the options
// through which it writes files, which the batch points into the run folder. The batch
// layer knows no command or option by name; everything it says about one comes from
// its CommandSpec.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace vergence::batch {

// An option through which a command writes a file; the batch sets it to `file` inside
// the run folder, so a manifest may not set it (nor any of its aliases).
struct OutputOption {
  std::string option;                // long name without dashes
  std::vector<std::string> aliases;  // the option's other names (e.g. a short name)
  std::string file;                  // file name inside the run folder
};

// The options a command accepts (names without dashes -> takes a value), and the long
// names of those it requires.
struct CommandOptions {
  std::map<std::string, bool> takes_value;
  std::vector<std::string> required;
};

struct CommandSpec {
  std::string name;                // as manifests name it ("command")
  std::vector<std::string> words;  // its subcommand words on the command line
  // Where it writes the JSON summary the batch reads metrics from; none: no metrics.
  std::optional<OutputOption> summary;
  // Files a manifest may ask for in "outputs", by option name.
  std::vector<OutputOption> outputs;
  // A file it always writes, when its result is a file.
  std::optional<OutputOption> result;
  // The option "seeds" derives when the manifest names none; "": it must name one.
  std::string seed_option;
  // Its options; std::nullopt: parameter names and values are not checked.
  std::optional<CommandOptions> options;

  // Every option name the batch sets itself (summary, outputs, result, with aliases).
  std::set<std::string> ManagedOptions() const;
  // The output named `option` in `outputs`, or nullptr.
  const OutputOption* FindOutput(const std::string& option) const;
};

// The commands known to a batch, in registration order.
class CommandRegistry {
 public:
  // Adds `spec`; throws std::logic_error when its name is empty or taken.
  void Register(CommandSpec spec);
  // The command named `name`, or nullptr.
  std::shared_ptr<const CommandSpec> Find(const std::string& name) const;
  // Every command's name, in registration order.
  std::vector<std::string> Names() const;
  // The names of every output any command offers, first-registered first, once each.
  std::vector<std::string> OutputNames() const;
  bool empty() const { return commands_.empty(); }

 private:
  std::vector<std::shared_ptr<const CommandSpec>> commands_;
};

// The process's registry: the app registers its commands here at start-up, and
// manifests are read against it unless ManifestOptions names another.
CommandRegistry& ProcessCommands();

// The file a summary option writes in the run folder (what the batch reads metrics from).
inline constexpr char kSummaryFile[] = "summary.json";

}  // namespace vergence::batch
