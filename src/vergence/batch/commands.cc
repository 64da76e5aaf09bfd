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
  if (Find(spec.name)) {
    throw std::logic_error("batch: command '" + spec.name + "' is registered twice");
  }
  commands_.push_back(std::make_shared<const CommandSpec>(std::move(spec)));
}

std::shared_ptr<const CommandSpec> CommandRegistry::Find(const std::string& name) const {
  for (const auto& c : commands_) {
    if (c->name == name) return c;
  }
  return nullptr;
}

std::vector<std::string> CommandRegistry::Names() const {
  std::vector<std::string> out;
  for (const auto& c : commands_) out.push_back(c->name);
  return out;
}

std::vector<std::string> CommandRegistry::OutputNames() const {
  std::vector<std::string> out;
  for (const auto& c : commands_) {
    for (const OutputOption& o : c->outputs) {
      if (std::find(out.begin(), out.end(), o.option) == out.end()) out.push_back(o.option);
    }
  }
  return out;
}

CommandRegistry& ProcessCommands() {
  static CommandRegistry registry;
  return registry;
}

}  // namespace vergence::batch
