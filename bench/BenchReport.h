#pragma once

#include <filesystem>
#include <string>

namespace weft::bench {

//! "N x CPU model" of this machine, for the header of a benchmark table.
std::string machineDescription();

//! Replaces the text between "<!-- NAME:begin -->" and "<!-- NAME:end -->" in a markdown file
//! (appending the section when it is not there yet), so each benchmark owns one section.
void writeSection(const std::filesystem::path& markdown, const std::string& name,
                  const std::string& content);

}  // namespace weft::bench
