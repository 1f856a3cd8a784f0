// Shipped files found relative to the running binary (share.hpp).
#include "share.hpp"

#include <system_error>

namespace uwbkit {

std::filesystem::path shipped_file(std::string_view relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path exe_dir = ec ? fs::current_path(ec) : exe.parent_path();
  const fs::path rel(relative);
  const fs::path installed = exe_dir.parent_path() / "share" / "uwbkit" / rel;
  if (fs::exists(installed, ec)) return installed;
  const fs::path staged = exe_dir.parent_path().parent_path() / "share" / "uwbkit" / rel;
  if (fs::exists(staged, ec)) return staged;
  return installed;
}

}  // namespace uwbkit
