#include "vergence/batch/commands.h"

#include <algorithm>
#include <stdexcept>

namespace vergence::batch {

std::set<std::string> CommandSpec::ManagedOptions() const {
  std::set<std::string> s;
  auto add = [&s](const OutputOption& o) {
    s.insert(o.option);
    s.insert(o.aliases.begin(), o.aliases.end());
  };
  if (summary) add(*summary);
  for (const OutputOption& o : outputs) add(o);
  if (result) add(*result);
  return s;
}

const OutputOption* CommandSpec::FindOutput(const std::string& option) const {
  for (const OutputOption& o : outputs) {
    if (o.option == option) return &o;
  }
  return nullptr;
}

void CommandRegistry::Register(CommandSpec spec) {
  if (spec.name.empty() || spec.words.empty()) {
    throw std::logic_error("batch: a registered command needs a name and command line words");
  }
  std::vector<std::string> outputs;
  for (const OutputOption& o : spec.outputs) outputs.push_back(o.option);
  for (Entry& e : entries_) {
    if (e.name != spec.name) continue;
    if (e.spec) throw std::logic_error("batch: command '" + spec.name + "' is registered twice");
    e.spec = std::make_shared<const CommandSpec>(std::move(spec));
    e.outputs = std::move(outputs);
    return;
  }
  std::string name = spec.name;
  entries_.push_back(
      {std::move(name), std::make_shared<const CommandSpec>(std::move(spec)), std::move(outputs)});
}

void CommandRegistry::Defer(const std::string& name, std::vector<std::string> outputs,
                            std::function<void()> load) {
  for (const Entry& e : entries_) {
    if (e.name == name) throw std::logic_error("batch: command '" + name + "' is registered twice");
  }
  entries_.push_back({name, nullptr, std::move(outputs)});
  load_ = std::move(load);
}

std::shared_ptr<const CommandSpec> CommandRegistry::Find(const std::string& name) const {
  for (const Entry& e : entries_) {
    if (e.name != name) continue;
    if (!e.spec && load_) {
      // The deferred commands' library: loaded once, it registers them all (Register on
      // this registry, through the loader's own reference).
      const std::function<void()> load = std::move(load_);
      load_ = nullptr;
      load();
      return Find(name);
    }
    if (!e.spec) throw std::logic_error("batch: command '" + name + "' was never loaded");
    return e.spec;
  }
  return nullptr;
}

std::vector<std::string> CommandRegistry::Names() const {
  std::vector<std::string> out;
  for (const Entry& e : entries_) out.push_back(e.name);
  return out;
}

std::vector<std::string> CommandRegistry::OutputNames() const {
  std::vector<std::string> out;
  for (const Entry& e : entries_) {
    for (const std::string& o : e.outputs) {
      if (std::find(out.begin(), out.end(), o) == out.end()) out.push_back(o);
    }
  }
  return out;
}

CommandRegistry& ProcessCommands() {
  static CommandRegistry registry;
  return registry;
}

}  // namespace vergence::batch
