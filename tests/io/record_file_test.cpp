// A record file by its extension (io/record_file.hpp): jsonl holds every type, csv one; an
// unknown extension and a csv of two types are errors that name the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../../fuzz/record_equal.hpp"
#include "samples.hpp"
#include "uwb/io/record_file.hpp"

namespace uwb::io {
namespace {

namespace fs = std::filesystem;
using uwb::testing::same;

fs::path scratch(const std::string& name) { return fs::temp_directory_path() / ("uwb_record_file_test_" + name); }

TEST(RecordFile, JsonlRoundTripsEveryType) {
  const auto recs = uwb::testing::sample_records();
  const fs::path p = scratch("all.jsonl");
  write_records(p, recs);
  const auto back = read_records(p);
  ASSERT_EQ(back.size(), recs.size());
  for (std::size_t i = 0; i < recs.size(); ++i) EXPECT_TRUE(same(recs[i], back[i])) << i;
  fs::remove(p);
}

TEST(RecordFile, CsvRoundTripsOneTypeIncludingRxPayload) {
  for (const Record& r : uwb::testing::sample_records()) {
    const std::string type(record_type(r));
    const fs::path p = scratch("walk." + type + ".csv");  // the reader takes the type from the stem
    write_records(p, std::vector<Record>{r, r});
    const auto back = read_records(p);
    ASSERT_EQ(back.size(), 2u) << type;
    EXPECT_TRUE(same(r, back[1])) << type;
    fs::remove(p);
  }
}

TEST(RecordFile, CsvOfTwoTypesAndUnknownExtensionAreErrors) {
  const auto recs = uwb::testing::sample_records();
  ASSERT_NE(record_type(recs.front()), record_type(recs.back()));
  EXPECT_THROW(write_records(scratch("mixed.csv"), recs), std::invalid_argument);
  fs::remove(scratch("mixed.csv"));
  try {
    read_records(scratch("walk.txt"));
    FAIL() << "no error for .txt";
  } catch (const InputError& e) {
    EXPECT_EQ(e.kind(), "io");
    EXPECT_NE(std::string(e.what()).find("walk.txt"), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_records(scratch("walk.txt"), recs), InputError);
}

}  // namespace
}  // namespace uwb::io
