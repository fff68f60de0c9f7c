#include "CommandTable.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "common/Error.h"

namespace weft::cli {

namespace {

constexpr size_t kOptionColumn = 30;  // where an option's help starts in --help
constexpr size_t kWidth = 100;

// `text` wrapped at kWidth, every line after the first indented by `indent`.
std::string wrapped(const std::string& text, size_t indent, size_t firstColumn) {
  std::istringstream words(text);
  std::string word, out;
  size_t column = firstColumn;
  bool first = true;
  while (words >> word) {
    if (!first && column + 1 + word.size() > kWidth) {
      out += "\n" + std::string(indent, ' ');
      column = indent;
    } else if (!first) {
      out += " ";
      ++column;
    }
    out += word;
    column += word.size();
    first = false;
  }
  return out;
}

std::string optionWords(const Option& o) {
  return std::string("--") + o.name + (*o.argument ? std::string(" ") + o.argument : "");
}

// A table cell: a pipe would end it.
std::string cell(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

}  // namespace

std::vector<std::string> flagsOf(const std::vector<Command>& commands) {
  std::vector<std::string> flags{"help", "version"};
  for (const Command& c : commands)
    for (const Option& o : c.options)
      if (!*o.argument && std::find(flags.begin(), flags.end(), o.name) == flags.end())
        flags.push_back(o.name);
  return flags;
}

const Command* findCommand(const std::vector<Command>& commands, const std::string& name) {
  for (const Command& c : commands)
    if (name == c.name) return &c;
  return nullptr;
}

void requireKnownOptions(const Command& command, const Arguments& args) {
  std::vector<std::string> known;
  for (const Option& o : command.options) known.push_back(o.name);
  args.requireKnown(known);
}

Arguments parseOrExit(int argc, char** argv, const Command& program) {
  try {
    Arguments args(argc, argv, flagsOf({program}));
    if (args.flag("help")) {
      std::cout << helpText(program.name, {program}, "", "");
      std::exit(0);
    }
    requireKnownOptions(program, args);
    return args;
  } catch (const Error& e) {
    std::fprintf(stderr, "%s: %s\n", program.name, e.what());
    std::exit(2);
  }
}

std::string helpText(const std::string& program, const std::vector<Command>& commands,
                     const std::string& intro, const std::string& outro) {
  std::string text = intro.empty() ? "" : intro + "\ncommands:\n";
  for (const Command& c : commands) {
    for (const char* usage : c.usages) text += "  " + std::string(usage) + "\n";
    text += "      " + wrapped(c.summary, 6, 6) + "\n";
    for (const Option& o : c.options) {
      std::string line = "      " + optionWords(o);
      line += line.size() + 2 <= kOptionColumn ? std::string(kOptionColumn - line.size(), ' ')
                                               : "\n" + std::string(kOptionColumn, ' ');
      text += line + wrapped(o.help, kOptionColumn, kOptionColumn) + "\n";
    }
  }
  return text + outro;
}

std::string markdownReference(const std::string& program, const std::vector<Command>& commands) {
  std::string text;
  for (const Command& c : commands) {
    text += "### `" + program + " " + c.name + "`\n\n";
    for (const char* usage : c.usages) text += "    " + program + " " + usage + "\n";
    text += "\n" + std::string(c.summary) + "\n";
    if (!c.options.empty()) {
      text += "\n| option | meaning |\n|---|---|\n";
      for (const Option& o : c.options) {
        text += "| `" + cell(optionWords(o)) + "` | " + cell(o.help) + " |\n";
      }
    }
    text += "\n";
  }
  return text;
}

}  // namespace weft::cli
