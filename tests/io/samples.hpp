// Sample records of every type for the io tests: each type with and without its optional
// fields, ids that need quoting in CSV, and doubles chosen to catch a lossy writer (1/3, the
// smallest subnormal, the largest double, -0.0, a Unix time in seconds with microseconds).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "uwb/core/records.hpp"

namespace uwb::testing {

inline std::vector<Record> sample_records() {
  constexpr double kMaxD = std::numeric_limits<double>::max();
  constexpr double kDenorm = std::numeric_limits<double>::denorm_min();
  constexpr std::int64_t kMaxI = std::numeric_limits<std::int64_t>::max();
  constexpr std::int64_t kMinI = std::numeric_limits<std::int64_t>::min();
  std::vector<Record> v;
  v.push_back(RangeRecord{.t = 0.1, .tag = "T1", .anchor = "A0", .range_m = 1.0 / 3,
                          .sigma_m = 0.05, .rssi_dbm = -80.25, .fp_dbm = -83.5, .seq = 42});
  v.push_back(RangeRecord{.t = -0.0, .tag = "tag,with \"quotes\"", .anchor = "Ä1", .range_m = 0});
  v.push_back(RangeRecord{.t = 1734567890.123456, .tag = " padded ", .anchor = "A2",
                          .range_m = kDenorm, .sigma_m = kMaxD, .rssi_dbm = -1e-300});
  v.push_back(TwrRecord{.t = 2, .initiator = "T1", .responder = "A0",
                        .scheme = TwrRecord::Scheme::kSingleSided,
                        .tx1 = 0, .rx1 = kMaxI, .tx2 = kMinI, .rx2 = (std::int64_t{1} << 40) - 1});
  v.push_back(TwrRecord{.t = 2.5, .initiator = "T1", .responder = "A1",
                        .scheme = TwrRecord::Scheme::kDoubleSided,
                        .tx1 = 1, .rx1 = 2, .tx2 = 3, .rx2 = 4, .tx3 = 5, .rx3 = -6});
  v.push_back(RxRecord{.t = 3, .rx = "T1", .tx = "A0", .seq = 17, .tx_ticks = 123456789012,
                       .rx_ticks = 987654321, .payload = {{"master_tx", 1.5e10}, {"z", -0.0}}});
  v.push_back(RxRecord{.t = 3.25, .rx = "T1", .tx = "A1", .seq = 0, .tx_ticks = -1, .rx_ticks = 0});
  v.push_back(TdoaRecord{.t = 4, .tag = "T1", .anchor_a = "A0", .anchor_b = "A1",
                         .ddiff_m = -2.718281828459045, .sigma_m = 0.1, .seq = 0});
  v.push_back(TdoaRecord{.t = 4.5, .tag = "T1", .anchor_a = "A1", .anchor_b = "A2", .ddiff_m = 0});
  v.push_back(CirRecord{.t = 5, .tx = "A0", .rx = "T1", .fp_index = 745.4375,
                        .re = {1, -2.5, 1e-7}, .im = {0, 0.1, -3}});
  v.push_back(CirRecord{.t = 5.5, .tx = "A0", .rx = "T1", .fp_index = 0, .mag = {0, 4, 5e5},
                        .rxpacc = 1024});
  v.push_back(CirRecord{.t = 6, .tx = "A1", .rx = "T1", .fp_index = 3, .re = {1}, .im = {2},
                        .mag = {2.23606797749979}, .rxpacc = 0});
  v.push_back(ImuRecord{.t = 7, .id = "T1", .acc_mps2 = {0.1, -9.80665, 0.3},
                        .gyro_rps = {1e-3, 2e-3, -3e-3}});
  v.push_back(ImuRecord{.t = 7.01, .id = "T1", .acc_mps2 = {0, 0, 0}, .gyro_rps = {1, 2, 3},
                        .mag_ut = std::array<double, 3>{20.5, -4, 43.25}});
  v.push_back(TruthRecord{.t = 8, .id = "T1", .x = 1.5, .y = -2.25, .z = 1e-9, .yaw_rad = 3.14159});
  v.push_back(TruthRecord{.t = 8.1, .id = "T2", .x = 0, .y = 0, .z = 0});
  PositionRecord p{.t = 9, .id = "T1", .x = 1, .y = 2, .z = 0.5, .status = "degenerate-geometry",
                   .n_used = 7, .pdop = 1.25};
  p.cov << 0.01, -0.002, 0.0, 0.02, 1e-5, 0.3;
  v.push_back(p);
  PositionRecord q{.t = 9.5, .id = "T2", .x = -1e6, .y = 123456789.123, .z = 0,
                   .status = "ok", .n_used = 0};
  v.push_back(q);
  return v;
}

}  // namespace uwb::testing
