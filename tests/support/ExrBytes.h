#pragma once

#include <cstdint>
#include <cstring>
#include <string>

namespace weft::test {

//! Where the header of a single-part OpenEXR file's bytes ends: at the null after its last
//! attribute (each a name, a type, a 4-byte size and the value). The table of the blocks' offsets
//! follows it. For tests that damage a written file on purpose.
inline size_t exrHeaderEnd(const std::string& bytes) {
  size_t at = 8;  // after the magic number and the version
  while (bytes[at] != 0) {
    const size_t type = bytes.find('\0', at) + 1, size = bytes.find('\0', type) + 1;
    uint32_t declared = 0;
    std::memcpy(&declared, &bytes[size], 4);
    at = size + 4 + declared;
  }
  return at;
}

}  // namespace weft::test
