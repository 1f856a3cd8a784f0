// Site files and the anchor check: round trip, errors that name the line of the offending key
// and its path (anchors[i].field), and check_anchors in strict and lenient mode.
#include <gtest/gtest.h>

#include "../../fuzz/record_equal.hpp"
#include "uwb/io/site.hpp"

namespace uwb::io {
namespace {

using uwb::testing::same;

TEST(Site, RoundTripsExactly) {
  Site s;
  s.anchors.push_back({.id = "A0", .p_world = Vec3(0, 0, 2.5)});
  s.anchors.push_back({.id = "A \"1\"", .p_world = Vec3(1.0 / 3, -0.0, 1e-300), .role = "master",
                       .bias_m = -0.05, .sigma_m = 0.1, .antenna_delay_s = 16385 * 15.65e-12});
  const std::string text = to_json(s);
  const Site back = parse_site(text, "s.json");
  EXPECT_TRUE(same(s, back)) << text;
  EXPECT_EQ(to_json(back), text);
}

TEST(Site, ReadsTheDesignExample) {
  const Site s = parse_site(
      R"({"anchors": [{"id": "A0", "x": 0, "y": 0, "z": 2.5}, {"id": "A1", "x": 5, "y": 0, "z": 2.5}]})",
      "site.json");
  ASSERT_EQ(s.anchors.size(), 2u);
  EXPECT_EQ(s.anchors[1].p_world, Vec3(5, 0, 2.5));
  EXPECT_EQ(s.find("A1"), 1);
}

struct BadSite {
  const char* name;
  const char* text;
  std::size_t line;
  const char* field;
  const char* kind;
};

class SiteBadInput : public ::testing::TestWithParam<BadSite> {};

TEST_P(SiteBadInput, NamesLineAndPath) {
  const BadSite& b = GetParam();
  try {
    parse_site(b.text, "site.json");
    FAIL() << "accepted: " << b.text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), b.line) << e.what();
    EXPECT_EQ(e.field(), b.field) << e.what();
    EXPECT_EQ(e.kind(), b.kind) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("site.json:" + std::to_string(b.line) + ": ", 0), 0u)
        << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, SiteBadInput,
    ::testing::Values(
        BadSite{"DuplicateId",
                "{\"anchors\": [\n {\"id\": \"A0\", \"x\": 0, \"y\": 0, \"z\": 1},\n"
                " {\"id\": \"A1\", \"x\": 0, \"y\": 0, \"z\": 1},\n"
                " {\"x\": 0, \"y\": 0, \"z\": 1,\n  \"id\": \"A0\"}]}",
                5, "anchors[2].id", "duplicate-id"},
        BadSite{"UnknownKey", "{\"anchors\": [\n {\"id\": \"A0\", \"x\": 0, \"y\": 0, \"z\": 1,\n \"zz\": 2}]}",
                3, "anchors[0].zz", "unknown-field"},
        BadSite{"MissingZ", "{\"anchors\": [\n\n {\"id\": \"A0\", \"x\": 0, \"y\": 0}]}", 3,
                "anchors[0].z", "missing-field"},
        BadSite{"StringCoordinate", "{\"anchors\": [{\"id\": \"A0\", \"x\": 0, \"y\": 0,\n\"z\": \"2.5\"}]}",
                2, "anchors[0].z", "wrong-type"},
        BadSite{"NegativeSigma", "{\"anchors\": [{\"id\": \"A0\", \"x\": 0, \"y\": 0, \"z\": 0, \"sigma_m\": -1}]}",
                1, "anchors[0].sigma_m", "out-of-range"},
        BadSite{"NaN", "{\"anchors\": [\n{\"id\": \"A0\", \"x\": NaN, \"y\": 0, \"z\": 0}]}", 2, "x",
                "non-finite"},
        BadSite{"Malformed", "{\"anchors\": [\n{\"id\": \"A0\",, \"x\": 0}]}", 2, "", "malformed"},
        BadSite{"NoAnchors", "{\"anchors\": []}", 1, "anchors", "empty"},
        BadSite{"AnchorsMissing", "{}", 1, "anchors", "missing-field"},
        BadSite{"TopLevelKey", "{\"anchors\": [],\n \"name\": \"hall\"}", 2, "name", "unknown-field"},
        BadSite{"NotAnObject", "[1]", 1, "", "wrong-type"},
        BadSite{"AnchorNotObject", "{\"anchors\": [1]}", 1, "anchors[0]", "wrong-type"},
        BadSite{"DuplicateKey", "{\"anchors\": [{\"id\": \"A0\", \"x\": 0, \"y\": 0, \"z\": 0,\n\"x\": 1}]}",
                2, "x", "duplicate-field"},
        BadSite{"Empty", "", 1, "", "malformed"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Site, MissingFileIsAnIoError) {
  try {
    read_site("/nonexistent/site.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.kind(), "io");
    EXPECT_EQ(e.file(), "/nonexistent/site.json");
  }
}

Site two_anchors() {
  Site s;
  s.anchors.push_back({.id = "A0"});
  s.anchors.push_back({.id = "A1"});
  return s;
}

TEST(CheckAnchors, StrictNamesTheSourceLine) {
  std::vector<Record> recs = {RangeRecord{.tag = "T", .anchor = "A0", .range_m = 1},
                              TdoaRecord{.tag = "T", .anchor_a = "A1", .anchor_b = "A9"}};
  try {
    check_anchors(recs, two_anchors(), "w.jsonl");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "w.jsonl:2: anchor_b: unknown anchor \"A9\" (not in the site)");
    EXPECT_EQ(e.kind(), "unknown-anchor");
  }
  const std::vector<std::size_t> lines = {10, 12};
  try {
    check_anchors(recs, two_anchors(), "w.jsonl", {}, nullptr, &lines);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 12u);
  }
}

TEST(CheckAnchors, LenientRemovesAndCountsAndKeepsLinesInStep) {
  std::vector<Record> recs = {RangeRecord{.tag = "T", .anchor = "A0", .range_m = 1},
                              RangeRecord{.tag = "T", .anchor = "B", .range_m = 1},
                              TruthRecord{.id = "T"},
                              RangeRecord{.tag = "T", .anchor = "A1", .range_m = 1}};
  ReadReport rep;
  rep.lines = 5;
  rep.records = 4;
  rep.record_lines = {1, 2, 4, 5};
  check_anchors(recs, two_anchors(), "w.jsonl", {.lenient = true}, &rep);
  ASSERT_EQ(recs.size(), 3u);
  EXPECT_EQ(std::get<RangeRecord>(recs[2]).anchor, "A1");
  EXPECT_EQ(rep.record_lines, (std::vector<std::size_t>{1, 4, 5}));
  EXPECT_EQ(rep.summary(), "read 5 lines: 3 records, 1 skipped (1 unknown-anchor)");
  EXPECT_EQ(rep.first_errors.at(0), "w.jsonl:2: anchor: unknown anchor \"B\" (not in the site)");
}

}  // namespace
}  // namespace uwb::io
