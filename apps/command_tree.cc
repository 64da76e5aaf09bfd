#include "command_tree.h"

#include <cctype>
#include <cstdio>
#include <functional>
#include <sstream>

#include "cli_common.h"
#include "vergence/util/error.h"
#include "vergence/util/suggest.h"

namespace vergence::cli {
namespace {

bool TakesValue(const CLI::Option& o) { return o.get_type_size() != 0; }

// The ways an option is typed: "--model", "-o".
std::vector<std::string> Spellings(const CLI::Option& o) {
  std::vector<std::string> out;
  for (const std::string& l : o.get_lnames()) out.push_back("--" + l);
  for (const std::string& s : o.get_snames()) out.push_back("-" + s);
  return out;
}

// A command path as the completion scripts' case labels spell it: "stability-map planar"
// -> "/stability-map/planar", the root "".
std::string PathKey(const std::string& path) {
  std::string key = path.empty() ? "" : "/" + path;
  for (char& ch : key) ch = ch == ' ' ? '/' : ch;
  return key;
}

std::vector<std::string> Names(const std::vector<const CLI::App*>& apps) {
  std::vector<std::string> out;
  for (const CLI::App* a : apps) out.push_back(a->get_name());
  return out;
}

const CLI::App* FindSubcommand(const CLI::App& app, const std::string& name) {
  for (const CLI::App* sub : Subcommands(app)) {
    if (sub->get_name() == name) return sub;
  }
  return nullptr;
}

bool HasPositionals(const CLI::App& app) {
  return !app.get_options([](const CLI::Option* o) { return o->get_positional(); }).empty();
}

bool LooksLikeOption(const std::string& w) {
  return w.size() > 1 && w[0] == '-' && !IsNegativeValue(w);
}

// Calls `visit(app, path)` for `root` and every command below it, depth first; `path` is
// the words that select the command ("" for the root, "stability-map planar").
void Walk(const CLI::App& app, const std::string& path,
          const std::function<void(const CLI::App&, const std::string&)>& visit) {
  visit(app, path);
  for (const CLI::App* sub : Subcommands(app)) {
    Walk(*sub, path.empty() ? sub->get_name() : path + " " + sub->get_name(), visit);
  }
}

std::string Join(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : " ") + w;
  return out;
}

// The first line of a help text, cut to `max` characters, for zsh's descriptions.
std::string Summary(const std::string& text, std::size_t max = 70) {
  std::string s = text.substr(0, text.find('\n'));
  if (s.size() > max) s = s.substr(0, max - 3) + "...";
  return s;
}

// Quotes for a single-quoted shell word.
std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// zsh's _describe takes "name:description" with ':' in the name escaped.
std::string DescribeEntry(const std::string& name, const std::string& description) {
  std::string n;
  for (char c : name) n += c == ':' ? std::string("\\:") : std::string(1, c);
  return ShellQuote(n + ":" + Summary(description));
}

struct CommandInfo {
  std::string path;
  std::vector<std::string> subcommands, options, valued;
  std::vector<std::pair<std::string, std::string>> sub_help, option_help;
  std::vector<std::pair<std::string, std::vector<std::string>>> choices;  // option -> values
  std::vector<std::string> positional_values;  // of a positional restricted by Choices()
};

std::vector<CommandInfo> Collect(const CLI::App& root) {
  std::vector<CommandInfo> out;
  Walk(root, "", [&](const CLI::App& app, const std::string& path) {
    CommandInfo c;
    c.path = path;
    for (const CLI::App* sub : Subcommands(app)) {
      c.subcommands.push_back(sub->get_name());
      c.sub_help.emplace_back(sub->get_name(), sub->get_description());
    }
    for (const CLI::Option* o : app.get_options()) {
      if (!o->nonpositional()) {
        if (const std::vector<std::string>* v = ChoicesOf(o)) {
          c.positional_values.insert(c.positional_values.end(), v->begin(), v->end());
        }
        continue;
      }
      for (const std::string& n : Spellings(*o)) {
        c.options.push_back(n);
        c.option_help.emplace_back(n, o->get_description());
        if (TakesValue(*o)) c.valued.push_back(n);
        if (const std::vector<std::string>* v = ChoicesOf(o)) c.choices.emplace_back(n, *v);
      }
    }
    out.push_back(std::move(c));
  });
  return out;
}

// The shell function that finds which command the words typed so far select: it walks the
// words, descending wherever a word names a subcommand of the current command (a bash and
// zsh case statement over "path/word").
std::string PathFinder(const std::vector<CommandInfo>& commands, const std::string& word_i,
                       const std::string& first, const std::string& current) {
  std::ostringstream s;
  s << "  local p='' w i\n"
    << "  for ((i = " << first << "; i < " << current << "; i++)); do\n"
    << "    w=" << word_i << "\n"
    << "    case \"$p/$w\" in\n";
  for (const CommandInfo& c : commands) {
    for (const std::string& sub : c.subcommands) {
      const std::string key = ShellQuote(PathKey(c.path.empty() ? sub : c.path + " " + sub));
      s << "      " << key << ") p=" << key << " ;;\n";
    }
  }
  s << "    esac\n  done\n";
  return s.str();
}

std::string CasePath(const CommandInfo& c) { return ShellQuote(PathKey(c.path)); }

std::string BashScript(const CLI::App& root) {
  const std::vector<CommandInfo> commands = Collect(root);
  std::ostringstream s;
  s << "# bash completion for vergence, generated by `vergence completion bash` from its\n"
    << "# command tree. Load it with: source <(vergence completion bash)\n"
    << "_vergence() {\n"
    << "  local cur=\"${COMP_WORDS[COMP_CWORD]}\" prev=\"${COMP_WORDS[COMP_CWORD-1]}\"\n"
    << PathFinder(commands, "${COMP_WORDS[i]}", "1", "COMP_CWORD")
    << "  local subs='' opts='' valued='' words=''\n"
    << "  case \"$p\" in\n";
  for (const CommandInfo& c : commands) {
    s << "    " << CasePath(c) << ")\n"
      << "      subs=" << ShellQuote(Join(c.subcommands)) << "\n"
      << "      opts=" << ShellQuote(Join(c.options)) << "\n"
      << "      valued=" << ShellQuote(Join(c.valued)) << "\n"
      << "      words=" << ShellQuote(Join(c.positional_values)) << "\n";
    if (!c.choices.empty()) {
      s << "      case \"$prev\" in\n";
      for (const auto& [option, values] : c.choices) {
        s << "        " << ShellQuote(option) << ") COMPREPLY=($(compgen -W "
          << ShellQuote(Join(values)) << " -- \"$cur\")); return ;;\n";
      }
      s << "      esac\n";
    }
    s << "      ;;\n";
  }
  s << "  esac\n"
    << "  if [[ \" $valued \" == *\" $prev \"* ]]; then\n"
    << "    COMPREPLY=($(compgen -f -- \"$cur\")); return\n"
    << "  fi\n"
    << "  if [[ \"$cur\" == -* ]]; then\n"
    << "    COMPREPLY=($(compgen -W \"$opts\" -- \"$cur\"))\n"
    << "  elif [[ -n \"$subs$words\" ]]; then\n"
    << "    COMPREPLY=($(compgen -W \"$subs $words\" -- \"$cur\"))\n"
    << "  else\n"
    << "    COMPREPLY=($(compgen -f -- \"$cur\"))\n"
    << "  fi\n"
    << "}\n"
    << "complete -o filenames -F _vergence vergence\n";
  return s.str();
}

std::string ZshScript(const CLI::App& root) {
  const std::vector<CommandInfo> commands = Collect(root);
  std::ostringstream s;
  s << "#compdef vergence\n"
    << "# zsh completion for vergence, generated by `vergence completion zsh` from its command\n"
    << "# tree. Put it in a folder of $fpath as _vergence, or load it with:\n"
    << "#   source <(vergence completion zsh)\n"
    << "_vergence() {\n"
    << "  local cur=${words[CURRENT]} prev=${words[CURRENT-1]}\n"
    << PathFinder(commands, "${words[i]}", "2", "CURRENT")
    << "  local -a subs opts values positional\n"
    << "  local valued=''\n"
    << "  case \"$p\" in\n";
  for (const CommandInfo& c : commands) {
    s << "    " << CasePath(c) << ")\n      subs=(";
    for (const auto& [name, help] : c.sub_help) s << " " << DescribeEntry(name, help);
    s << " )\n      opts=(";
    for (const auto& [name, help] : c.option_help) s << " " << DescribeEntry(name, help);
    s << " )\n      positional=(";
    for (const std::string& v : c.positional_values) s << " " << ShellQuote(v);
    s << " )\n      valued=" << ShellQuote(Join(c.valued)) << "\n";
    if (!c.choices.empty()) {
      s << "      case \"$prev\" in\n";
      for (const auto& [option, values] : c.choices) {
        s << "        " << ShellQuote(option) << ") values=(";
        for (const std::string& v : values) s << " " << ShellQuote(v);
        s << " ); compadd -a values; return ;;\n";
      }
      s << "      esac\n";
    }
    s << "      ;;\n";
  }
  s << "  esac\n"
    << "  if [[ \" $valued \" == *\" $prev \"* ]]; then\n"
    << "    _files; return\n"
    << "  fi\n"
    << "  if [[ $cur == -* ]]; then\n"
    << "    _describe -t options 'option' opts\n"
    << "  elif (( ${#subs} )); then\n"
    << "    _describe -t commands 'command' subs\n"
    << "  elif (( ${#positional} )); then\n"
    << "    compadd -a positional\n"
    << "  else\n"
    << "    _files\n"
    << "  fi\n"
    << "}\n"
    << "if [[ $zsh_eval_context[-1] == loadautofunc ]]; then\n"
    << "  _vergence \"$@\"\n"
    << "else\n"
    << "  compdef _vergence vergence\n"
    << "fi\n";
  return s.str();
}

}  // namespace

bool IsNegativeValue(const std::string& word) {
  return word.size() >= 2 && word[0] == '-' &&
         (std::isdigit(static_cast<unsigned char>(word[1])) || word[1] == '.');
}

std::vector<const CLI::App*> Subcommands(const CLI::App& app) {
  std::vector<const CLI::App*> out;
  for (const CLI::App* sub : app.get_subcommands(
           [](const CLI::App* a) { return !a->get_name().empty() && !a->get_group().empty(); })) {
    out.push_back(sub);
  }
  return out;
}

std::vector<std::string> OptionNames(const CLI::App& app) {
  std::vector<std::string> out;
  for (const CLI::Option* o : app.get_options()) {
    for (const std::string& n : Spellings(*o)) out.push_back(n);
  }
  return out;
}

std::string UnknownWord(const CLI::App& root, const std::vector<std::string>& args) {
  const CLI::App* app = &root;
  std::string path = "vergence";
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& w = args[i];
    if (w == "--") break;
    if (LooksLikeOption(w)) {
      const std::string name = w.substr(0, w.find('='));
      const CLI::Option* o = app->get_option_no_throw(name);
      if (o == nullptr) {
        return "unknown option '" + name + "' for '" + path + "'" +
               util::DidYouMean(name, OptionNames(*app)) + " (see '" + path + " --help')";
      }
      if (TakesValue(*o) && w.find('=') == std::string::npos) {
        // The option's values: one, or (a list option) every word up to the next option.
        const bool list = o->get_items_expected_max() > 1;
        do {
          ++i;
        } while (list && i + 1 < args.size() && !LooksLikeOption(args[i + 1]));
      }
      continue;
    }
    if (const CLI::App* sub = FindSubcommand(*app, w)) {
      app = sub;
      path += " " + w;
      continue;
    }
    if (HasPositionals(*app)) continue;        // a positional argument: the parser judges it
    if (Subcommands(*app).empty()) return "";  // an extra word: the parser reports it
    const std::vector<std::string> names = Names(Subcommands(*app));
    return "unknown command '" + w + "'" + (app == &root ? "" : " for '" + path + "'") +
           util::DidYouMean(w, names) + " (commands: " + util::OneOf(names) + ")";
  }
  return "";
}

std::string CompletionScript(const CLI::App& root, const std::string& shell) {
  if (shell == "bash") return BashScript(root);
  if (shell == "zsh") return ZshScript(root);
  throw InputError("shell: expected bash or zsh, got '" + shell + "'" +
                   util::DidYouMean(shell, {"bash", "zsh"}));
}

void RegisterCompletion(CLI::App* app) {
  auto shell = std::make_shared<std::string>();
  CLI::App* cmd = app->add_subcommand(
      "completion",
      "Print a shell completion script generated from vergence's commands and options.\n"
      "bash: source <(vergence completion bash), or save it in "
      "/etc/bash_completion.d/vergence.\n"
      "zsh: source <(vergence completion zsh), or save it as _vergence in a folder of "
      "$fpath.");
  Choices(cmd->add_option("shell", *shell, "bash or zsh")->required(), {"bash", "zsh"});
  cmd->callback([app, shell] {
    const std::string script = CompletionScript(*app, *shell);
    std::fwrite(script.data(), 1, script.size(), stdout);
  });
}

}  // namespace vergence::cli
