// The error type every stage throws for bad input (a config, a data file, a
// command-line argument): the command line maps it to exit code 2 and prints
// its message in one or two lines. Anything else that escapes is an internal
// failure (exit code 1). Kept free of other includes so every stage can use it.
#pragma once

#include <stdexcept>
#include <string>

namespace talus {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace talus
