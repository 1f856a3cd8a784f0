/// @file site.hpp
/// The site file (DESIGN.md): `{"anchors": [{"id": "A0", "x": 0, "y": 0, "z": 2.5}, ...]}` with
/// optional per-anchor `role`, `bias_m`, `sigma_m`, `antenna_delay_s`. Ids must be unique and
/// coordinates finite; an unknown key is an error naming its path (`anchors[2].zz`).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/io/error.hpp"

namespace uwb::io {

Site parse_site(std::string_view json_text, std::string_view file);
Site read_site(const std::filesystem::path& path);
std::string to_json(const Site& site);

/// Checks that every anchor id the records name is in `site`; with `opts.lenient` removes the
/// offending records and counts them (kind "unknown-anchor"), else throws naming the record's
/// position in `records` as its line (1-based) unless `lines` gives the source line of each.
void check_anchors(std::vector<Record>& records, const Site& site, std::string_view file,
                   const ReadOptions& opts = {}, ReadReport* report = nullptr,
                   const std::vector<std::size_t>* lines = nullptr);

}  // namespace uwb::io
