// What an options check throws, for tests that assert the key it names.
#pragma once

#include <string>

#include "core/types.h"

namespace floorbench::test {

// The key of the OptionError that f() throws; "" when it throws none.
template <typename F>
std::string OptionErrorKey(F f) {
  try {
    f();
  } catch (const OptionError& e) {
    return e.key();
  }
  return "";
}

}  // namespace floorbench::test
