// seamgen — errors raised by the engine.
//
// Every engine function reports failure by throwing seamgen::Error with a
// one-line message a user can act on (it names the file or the element and
// the problem). The CLI and the public API catch it at their boundary.
#pragma once

#include <stdexcept>
#include <string>

namespace seamgen {

enum class ErrorCode {
  kIo,            // file missing, unreadable, unwritable
  kFormat,        // unsupported or malformed file
  kInvalidMesh,   // empty, non-finite coordinates, bad indices
  kInvalidArgument,
  kInternal,
};

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message)
      : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

}  // namespace seamgen
