// The follower's calibration file (io/calibration_file.hpp): round trip, defaults, and errors
// that name the line and path of the offending key.
#include "uwb/io/calibration_file.hpp"

#include <gtest/gtest.h>

namespace uwb::io {
namespace {

TEST(CalibrationFile, RoundTripsExactly) {
  CalibrationFile f;
  f.calibration = follow::thesis_table_3_1();
  f.ids = {"a1", "a2", "a3"};
  f.calibration.anchors[2].bias_slope = 0.02;
  f.calibration.anchors[2].bias_slope_u = 1e-4;
  f.calibration.anchors[1].n_rejected = 10;
  f.calibration.anchors[0].status = SolveStatus::kDegenerateGeometry;
  const std::string text = to_json(f);
  const CalibrationFile back = parse_calibration(text, "cal.json");
  ASSERT_EQ(back.ids, f.ids);
  ASSERT_EQ(back.calibration.anchors.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& a = f.calibration.anchors[i];
    const auto& b = back.calibration.anchors[i];
    EXPECT_EQ(a.bias0_m, b.bias0_m);
    EXPECT_EQ(a.bias_slope, b.bias_slope);
    EXPECT_EQ(a.sigma_m, b.sigma_m);
    EXPECT_EQ(a.bias0_u_m, b.bias0_u_m);
    EXPECT_EQ(a.bias_slope_u, b.bias_slope_u);
    EXPECT_EQ(a.n_samples, b.n_samples);
    EXPECT_EQ(a.n_rejected, b.n_rejected);
    EXPECT_EQ(a.status, b.status);
  }
  EXPECT_EQ(to_json(back), text);
}

TEST(CalibrationFile, MinimalEntryTakesDefaultsAndGivesRangeModels) {
  const CalibrationFile f = parse_calibration(
      R"({"anchors": [{"id": "a1", "bias_m": 0.584, "sigma_m": 0.041}]})", "cal.json");
  ASSERT_EQ(f.calibration.anchors.size(), 1u);
  const auto& a = f.calibration.anchors[0];
  EXPECT_EQ(a.bias_slope, 0.0);
  EXPECT_EQ(a.status, SolveStatus::kOk);
  EXPECT_TRUE(f.calibration.ok());
  EXPECT_NEAR(f.calibration.range_models()[0].correct(2.584).range_m, 2.0, 1e-12);
}

struct BadCal {
  const char* name;
  const char* text;
  std::size_t line;
  const char* field;
  const char* kind;
};

class CalibrationFileErrors : public ::testing::TestWithParam<BadCal> {};

TEST_P(CalibrationFileErrors, NameLineFieldAndKind) {
  const BadCal& c = GetParam();
  try {
    parse_calibration(c.text, "cal.json");
    FAIL() << "no error for " << c.name;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "cal.json");
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(e.field(), c.field) << e.what();
    EXPECT_EQ(e.kind(), c.kind) << e.what();
  }
}

// Entries as raw strings; CAL_A is a valid anchor prefix.
#define CAL_A R"({"id": "a", "bias_m": 0, "sigma_m": 1)"
INSTANTIATE_TEST_SUITE_P(
    Cases, CalibrationFileErrors,
    ::testing::Values(
        BadCal{"not_object", "[1]", 1, "", "wrong-type"},
        BadCal{"no_anchors", "{}", 1, "anchors", "missing-field"},
        BadCal{"empty", R"({"anchors": []})", 1, "anchors", "empty"},
        BadCal{"top_unknown", "{\"anchors\": [],\n \"x\": 1}", 2, "x", "unknown-field"},
        BadCal{"unknown", "{\"anchors\": [\n" CAL_A ",\n \"sigma\": 1}]}", 3, "anchors[0].sigma",
               "unknown-field"},
        BadCal{"missing_sigma", R"({"anchors": [{"id": "a", "bias_m": 0}]})", 1,
               "anchors[0].sigma_m", "missing-field"},
        BadCal{"negative_sigma",
               "{\"anchors\": [\n{\"id\": \"a\",\n \"bias_m\": 0,\n"
               " \"sigma_m\": -1}]}",
               4, "anchors[0].sigma_m", "out-of-range"},
        BadCal{"slope", R"({"anchors": [)" CAL_A R"(, "bias_slope": -1}]})", 1,
               "anchors[0].bias_slope", "out-of-range"},
        BadCal{"wrong_type", R"({"anchors": [{"id": "a", "bias_m": "0.5", "sigma_m": 1}]})", 1,
               "anchors[0].bias_m", "wrong-type"},
        BadCal{"duplicate", R"({"anchors": [)" CAL_A "},\n" CAL_A "}]}", 2, "anchors[1].id",
               "duplicate-id"},
        BadCal{"status", R"({"anchors": [)" CAL_A R"(, "status": "fine"}]})", 1,
               "anchors[0].status", "bad-value"},
        BadCal{"rejected", R"({"anchors": [)" CAL_A R"(, "n_samples": 5, "n_rejected": 6}]})", 1,
               "anchors[0].n_rejected", "inconsistent"}),
    [](const ::testing::TestParamInfo<BadCal>& i) { return std::string(i.param.name); });
#undef CAL_A

TEST(CalibrationFile, WriterRefusesNonFiniteAndMismatchedIds) {
  CalibrationFile f;
  f.calibration = follow::thesis_table_3_1();
  f.ids = {"a1", "a2"};
  EXPECT_THROW(to_json(f), std::invalid_argument);
  f.ids.push_back("a3");
  f.calibration.anchors[1].sigma_m = std::nan("");
  EXPECT_THROW(to_json(f), std::invalid_argument);
}

TEST(CalibrationFile, MissingFileNamesIt) {
  try {
    read_calibration("/nonexistent/cal.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/cal.json");
    EXPECT_EQ(e.kind(), "io");
  }
}

}  // namespace
}  // namespace uwb::io
