// Files uwbkit ships (the scenarios of scenarios/, the examples of data/examples/): found beside
// the running binary, never through a source-tree path compiled into it. An installed uwbkit
// lives in <prefix>/bin and its files in <prefix>/share/uwbkit (`make install PREFIX=...`); the
// build tree stages the same files in <build>/share/uwbkit, two levels above
// <build>/apps/uwbkit/uwbkit. A moved or copied prefix keeps working.
#pragma once

#include <filesystem>
#include <string_view>

namespace uwbkit {

/// The shipped file `relative` (e.g. "scenarios/demo-lab.yaml"): the first existing one of
/// <exe dir>/../share/uwbkit/<relative> and <exe dir>/../../share/uwbkit/<relative>, where
/// <exe dir> is the folder of the running binary (/proc/self/exe, symlinks resolved). When
/// neither exists, the installed location, so that the error reading it names where it was
/// looked for.
std::filesystem::path shipped_file(std::string_view relative);

}  // namespace uwbkit
