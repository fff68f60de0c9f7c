#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "common/Error.h"

namespace weft::test {

//! Expects `f` to throw weft::Error with `text` somewhere in its message.
inline void expectError(const std::function<void()>& f, const std::string& text) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one mentioning \"" << text << "\"";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

}  // namespace weft::test
