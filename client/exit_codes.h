// Exit codes of `sabodem`, for scripts (README lists them).
#pragma once

namespace sabodem::cli {

enum ExitCode : int {
  kOk = 0,
  kError = 1,        // anything not below (an internal error, a file that cannot be written)
  kUsage = 2,        // wrong command line
  kInvalidCase = 3,  // the case has problems (each printed with its field path)
  kJobFailed = 4,    // the job ran and failed (the engine's error is printed)
  kJobCancelled = 5,
  kJobInterrupted = 6,    // the server stopped while the job ran
  kUnreachable = 7,       // no server at the address (or TLS/handshake failed)
  kNotFound = 8,          // no such job or result file
  kBusy = 9,              // the server's queue is full: retry later
  kUnauthenticated = 10,  // missing or wrong token
  kDetached = 11,         // Ctrl-C: stopped watching, the job keeps running
  kConflict = 12,    // the request id names another case's job, or the job is not in a state for it
  kNotServing = 13,  // `health`: the server answers but is not serving (starting or stopping)
};

}  // namespace sabodem::cli
