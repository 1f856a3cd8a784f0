// Small helpers on the shared record structs.
#include "uwb/core/records.hpp"

namespace uwb {

std::string_view record_type(const Record& r) noexcept { return kRecordTypes[r.index()]; }

double record_time(const Record& r) noexcept {
  return std::visit([](const auto& x) { return x.t; }, r);
}

int Site::find(std::string_view id) const noexcept {
  for (std::size_t i = 0; i < anchors.size(); ++i)
    if (anchors[i].id == id) return static_cast<int>(i);
  return -1;
}

}  // namespace uwb
