#pragma once

#include <string>
#include <vector>

#include "Arguments.h"

namespace weft::cli {

//! One option of a command: `--name ARGUMENT` (no argument: a flag) and what it does.
struct Option {
  const char* name;
  const char* argument;  //!< "" for a flag
  const char* help;
};

//! A command of a program: its name, how it is called, what it does, its options and the function
//! that runs it. The help text, the parser's flags and the check for unknown options all come from
//! this one list, and so does the README's command reference (a test compares them).
struct Command {
  const char* name;
  std::vector<const char*> usages;  //!< "info CLIP", one line each way of calling it
  const char* summary;              //!< what it does, a sentence or two
  std::vector<Option> options;
  int (*run)(const Arguments& args);
};

//! The options of every command that take no value, for Arguments.
std::vector<std::string> flagsOf(const std::vector<Command>& commands);
//! The command named `name`, or nullptr.
const Command* findCommand(const std::vector<Command>& commands, const std::string& name);
//! Throws weft::Error naming an option the command does not have.
void requireKnownOptions(const Command& command, const Arguments& args);

//! For a program that is one command (the benchmarks): parses argv against `program`'s options;
//! prints its help and exits 0 for --help; exits 2 naming a usage mistake (an unknown option, a
//! missing value).
Arguments parseOrExit(int argc, char** argv, const Command& program);

//! The --help text: `intro`, then each command with its options, then `outro`.
std::string helpText(const std::string& program, const std::vector<Command>& commands,
                     const std::string& intro, const std::string& outro);
//! The same as Markdown: a section per command with a table of its options.
std::string markdownReference(const std::string& program, const std::vector<Command>& commands);

}  // namespace weft::cli
