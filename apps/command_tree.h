// The command line's tree of commands and options, walked for two things a person sees
// before any command runs: an unknown command or option named with the nearest known ones
// ("unknown command 'stabilty-map'; did you mean 'stability-map'?"), and the shell
// completion scripts of `vergence completion`, generated from the same tree so that they
// can never list a command or option that does not exist or miss one that does.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace vergence::cli {

// A word that starts with '-' but is a (negative) number: "-3", "-.5", "-3:3:241".
bool IsNegativeValue(const std::string& word);

// Every subcommand of `app`, in the order they were added.
std::vector<const CLI::App*> Subcommands(const CLI::App& app);

// The option names of `app` as typed ("--model", "-o"), in the order they were added.
std::vector<std::string> OptionNames(const CLI::App& app);

// Walks `args` (without the program name, in order) down the tree from `root` and returns
// a message for the first word that is neither a command, an option of the command it
// follows nor a value: "unknown command 'X'; did you mean 'Y'?" or "unknown option '--x'
// for 'vergence stability-map planar'; did you mean '--y'?". Empty when every word is
// known; what the tree cannot judge (values, positional arguments) is left to the parser.
std::string UnknownWord(const CLI::App& root, const std::vector<std::string>& args);

// A completion script for `shell` ("bash" or "zsh"): commands, subcommands, options (with
// their descriptions in zsh), the values of options restricted by Choices(), and file
// names after options that take a value. Throws InputError for another shell.
std::string CompletionScript(const CLI::App& root, const std::string& shell);

// Registers `vergence completion bash|zsh` on `app` (the root, which must outlive it).
void RegisterCompletion(CLI::App* app);

}  // namespace vergence::cli
