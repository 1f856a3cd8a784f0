// Default and user-installed handlers for UWB_CHECK.
#include "uwb/core/check.hpp"

#include <atomic>
#include <cstdlib>

namespace uwb {
namespace {
std::atomic<CheckHandler> g_handler{nullptr};
}  // namespace

void set_check_handler(CheckHandler handler) noexcept { g_handler.store(handler); }

namespace detail {
void check_failed(const char* expr, const char* msg, const char* file, int line) {
  if (CheckHandler h = g_handler.load()) {
    h(expr, msg, file, line);
    std::abort();  // a handler that returns must not let the broken call carry on
  }
  throw PreconditionError(std::string(file) + ":" + std::to_string(line) + ": precondition `" +
                          expr + "` failed: " + msg);
}
}  // namespace detail
}  // namespace uwb
