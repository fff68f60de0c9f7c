#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace weft {

//! A numbered image-sequence name such as "out/shot.####.exr" or "out/shot.%04d.exr": the
//! frame number replaces the run of '#' (or the printf field), zero-padded to its width.
class SequencePattern {
 public:
  //! Parses a pattern; returns nothing when the name has no '#' run or %0Nd field.
  static std::optional<SequencePattern> parse(const std::string& pattern);

  //! The file name of one frame number.
  std::filesystem::path path(int frameNumber) const;
  int padding() const { return padding_; }
  //! The frame number of a file the pattern names (as path() writes it, with the same folder
  //! prefix), or nothing.
  std::optional<int> numberOf(const std::filesystem::path& file) const;

 private:
  std::string prefix_;
  std::string suffix_;
  int padding_ = 0;
};

}  // namespace weft
