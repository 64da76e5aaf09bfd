// The commands a batch can run, as the app registers them: the words on the command
// line, the options each accepts (read from the app's own parser), and the options
// through which it writes files, which the batch points into the run folder. The batch
// layer knows no command or option by name; everything it says about one comes from
// its CommandSpec.
#pragma once

#include <functional>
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

// The commands known to a batch, in registration order. A command may also be deferred:
// its parser lives in a library that is loaded only when a manifest names it (the
// calibration commands, which bring Ceres and OpenCV), so its name and outputs are known
// at once and its full spec on first use.
class CommandRegistry {
 public:
  // Adds `spec` (or completes the deferred command of that name); throws std::logic_error
  // when its name is empty or already registered.
  void Register(CommandSpec spec);
  // Names a command whose spec `load` will Register(): `outputs` are the output options it
  // offers (as in CommandSpec::outputs). The first Find() of any deferred command calls the
  // latest `load` once, which must register every deferred command.
  void Defer(const std::string& name, std::vector<std::string> outputs, std::function<void()> load);
  // The command named `name` (loading it when deferred), or nullptr.
  std::shared_ptr<const CommandSpec> Find(const std::string& name) const;
  // Every command's name, deferred ones included, in registration order.
  std::vector<std::string> Names() const;
  // The names of every output any command offers (deferred ones included),
  // first-registered first, once each.
  std::vector<std::string> OutputNames() const;
  bool empty() const { return entries_.empty(); }

 private:
  struct Entry {
    std::string name;
    std::shared_ptr<const CommandSpec> spec;  // null while deferred
    std::vector<std::string> outputs;         // the output options' names
  };
  std::vector<Entry> entries_;
  // Registers the deferred commands (through the loader's own reference to this registry);
  // mutable because a const Find() of a deferred command calls it, once.
  mutable std::function<void()> load_;
};

// The process's registry: the app registers its commands here at start-up, and
// manifests are read against it unless ManifestOptions names another.
CommandRegistry& ProcessCommands();

// The file a summary option writes in the run folder (what the batch reads metrics from).
inline constexpr char kSummaryFile[] = "summary.json";

}  // namespace vergence::batch
