// InputError message format and the ReadReport summary line (error.hpp).
#include <gtest/gtest.h>

#include "uwb/io/error.hpp"

namespace uwb::io {
namespace {

TEST(InputError, MessageNamesFileLineFieldRule) {
  const InputError e("walk.jsonl", 12, "range_m", "must be >= 0 (got -0.3)");
  EXPECT_STREQ(e.what(), "walk.jsonl:12: range_m: must be >= 0 (got -0.3)");
  EXPECT_EQ(e.kind(), "malformed");
  EXPECT_STREQ(InputError("f", 0, "", "empty file").what(), "f: empty file");
  EXPECT_STREQ(InputError("f", 3, "", "a\nb").what(), "f:3: a?b");
}

TEST(ReadReport, SummaryOrdersKindsByCount) {
  ReadReport r;
  r.lines = 1200;
  r.records = 1195;
  for (const char* k : {"unknown-anchor", "non-finite", "non-finite", "unknown-anchor", "non-finite"})
    r.add_skip(InputError("f", 1, "x", "y").with_kind(k));
  EXPECT_EQ(r.summary(), "read 1200 lines: 1195 records, 5 skipped (3 non-finite, 2 unknown-anchor)");
  EXPECT_EQ(r.first_errors.size(), 5u);
  for (int i = 0; i < 20; ++i) r.add_skip(InputError("f", 1, "x", "y"));
  EXPECT_EQ(r.first_errors.size(), ReadReport::kMaxKeptErrors);
}

TEST(ReadReport, SummaryListsOptionalValuesReadAsMissingPerFileAndField) {
  ReadReport r;
  r.lines = 10;
  r.records = 9;
  r.add_skip(InputError("b.csv", 10, "", "cut").with_kind("truncated"));
  r.add_missing("b.csv", "field.rssi");
  r.add_missing("b.csv", "field.rssi", 2);
  r.add_missing("a.csv", "field.rssi_fp");
  EXPECT_EQ(r.missing("b.csv", "field.rssi"), 3u);
  EXPECT_EQ(r.missing("b.csv", "field.rssi_fp"), 0u);
  EXPECT_EQ(r.missing_total(), 4u);
  EXPECT_EQ(r.summary(), "read 10 lines: 9 records, 1 skipped (1 truncated); optional values read "
                         "as missing: 1 field.rssi_fp in a.csv; 3 field.rssi in b.csv");
  ReadReport total;
  total.merge(r);
  total.merge(r);
  EXPECT_EQ(total.missing("b.csv", "field.rssi"), 6u);
  EXPECT_EQ(total.skipped_by_kind["truncated"], 2u);
  EXPECT_EQ(total.records, 18u);
}

}  // namespace
}  // namespace uwb::io
