/// @file check.hpp
/// Precondition checks for programmer errors (STYLE.md habit 5, first channel).
///
/// `UWB_CHECK(cond, msg)` fails loudly when a caller breaks a documented precondition. What
/// "loudly" means is the application's choice: the default handler throws
/// `uwb::PreconditionError`; an application may install its own (for example, one that aborts)
/// with `set_check_handler`. Bad external input is never reported through this channel: readers
/// return errors that name file, line and field, and numerical outcomes are status fields.
#pragma once

#include <stdexcept>
#include <string>

namespace uwb {

/// Thrown by the default check handler.
class PreconditionError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// Signature of a check handler: expression text, message, file and line of the failed check.
using CheckHandler = void (*)(const char* expr, const char* msg, const char* file, int line);

/// Installs `handler` (nullptr restores the default, which throws PreconditionError).
void set_check_handler(CheckHandler handler) noexcept;

namespace detail {
[[noreturn]] void check_failed(const char* expr, const char* msg, const char* file, int line);
}  // namespace detail

}  // namespace uwb

#define UWB_CHECK(cond, msg)                                              \
  do {                                                                    \
    if (!(cond)) ::uwb::detail::check_failed(#cond, (msg), __FILE__, __LINE__); \
  } while (false)
