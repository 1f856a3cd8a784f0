// JSON-lines codec: exact round trips of every record type, the written text, and one test per
// kind of bad input checking that the message names file, line and field (DESIGN.md, "Record
// formats"; docs/formats.md).
#include <gtest/gtest.h>

#include <sstream>

#include "../../fuzz/record_equal.hpp"
#include "samples.hpp"
#include "uwb/io/jsonl.hpp"

namespace uwb::io {
namespace {

using uwb::testing::same;

TEST(Jsonl, EveryRecordRoundTripsExactly) {
  for (const Record& r : uwb::testing::sample_records()) {
    const std::string line = to_jsonl(r);
    SCOPED_TRACE(line);
    EXPECT_EQ(line.find('\n'), std::string::npos);
    const Record back = parse_jsonl_line(line, "mem", 1);
    EXPECT_TRUE(same(r, back));
    EXPECT_EQ(to_jsonl(back), line);
  }
}

TEST(Jsonl, StreamRoundTripsAndSkipsBlankAndCommentLines) {
  const auto recs = uwb::testing::sample_records();
  std::stringstream ss;
  ss << "# a comment\n\n";
  for (const Record& r : recs) write_jsonl(ss, r);
  ReadReport rep;
  const auto back = read_jsonl(ss, "mem.jsonl", {}, &rep);
  ASSERT_EQ(back.size(), recs.size());
  for (std::size_t i = 0; i < recs.size(); ++i) EXPECT_TRUE(same(recs[i], back[i])) << i;
  EXPECT_EQ(rep.lines, recs.size() + 2);
  EXPECT_EQ(rep.records, recs.size());
  EXPECT_EQ(rep.record_lines.front(), 3u);
  EXPECT_EQ(rep.summary(), "read 20 lines: 18 records, 0 skipped");
}

TEST(Jsonl, WrittenTextIsCompactOrderedAndShortest) {
  EXPECT_EQ(to_jsonl(RangeRecord{.t = 0.5, .tag = "T1", .anchor = "A0", .range_m = 1.25}),
            R"({"type":"range","t":0.5,"tag":"T1","anchor":"A0","range_m":1.25})");
  EXPECT_EQ(to_jsonl(RangeRecord{.t = 0.1, .tag = "T", .anchor = "A", .range_m = -0.0}),
            R"({"type":"range","t":0.1,"tag":"T","anchor":"A","range_m":-0.0})");
  PositionRecord p{.t = 1, .id = "T1", .x = 1, .y = 2, .z = 3, .status = "ok", .n_used = 4};
  p.cov << 1, 0, 0, 2, 0, 3;
  EXPECT_EQ(to_jsonl(p), R"({"type":"position","t":1,"id":"T1","x":1,"y":2,"z":3,)"
                         R"("cov":[1,0,0,2,0,3],"status":"ok","n_used":4})");
  EXPECT_EQ(to_jsonl(RangeRecord{.t = 0, .tag = "a\"b\n", .anchor = "A", .range_m = 1}),
            R"({"type":"range","t":0,"tag":"a\"b\u000a","anchor":"A","range_m":1})");
}

TEST(Jsonl, WriterRejectsNonFiniteNumbers) {
  EXPECT_THROW(to_jsonl(RangeRecord{.t = 0, .tag = "T", .anchor = "A", .range_m = NAN}),
               std::invalid_argument);
  EXPECT_THROW(to_jsonl(RxRecord{.rx = "T", .tx = "A", .payload = {{"seq", 1}}}),
               std::invalid_argument);
}

TEST(Jsonl, ReadsIntegersAsDoublesAndNullAsAbsent) {
  const Record r = parse_jsonl_line(
      R"({"type":"range","t":3,"tag":"T","anchor":"A","range_m":2,"sigma_m":null})", "f", 1);
  const auto& g = std::get<RangeRecord>(r);
  EXPECT_EQ(g.t, 3.0);
  EXPECT_EQ(g.range_m, 2.0);
  EXPECT_FALSE(g.sigma_m);
}

TEST(Jsonl, RxKeepsExtraNumericFieldsAsPayload) {
  const Record r = parse_jsonl_line(
      R"({"type":"rx","t":1,"rx":"T","tx":"A0","seq":3,"tx_ticks":10,"rx_ticks":20,"m_tx":5.5})",
      "f", 1);
  const auto& x = std::get<RxRecord>(r);
  ASSERT_EQ(x.payload.size(), 1u);
  EXPECT_EQ(x.payload.at("m_tx"), 5.5);
}

// One bad line at line 3 of walk.jsonl (after two good ones): the error must name file, line,
// field and kind, and the message must start with "walk.jsonl:3: FIELD: ".
struct BadLine {
  const char* name;
  const char* text;
  const char* field;
  const char* kind;
  const char* rule_part;
};

class JsonlBadInput : public ::testing::TestWithParam<BadLine> {};

TEST_P(JsonlBadInput, NamesFileLineFieldAndRule) {
  const BadLine& b = GetParam();
  std::stringstream ss;
  ss << R"({"type":"range","t":0,"tag":"T","anchor":"A","range_m":1})" << '\n'
     << R"({"type":"truth","t":0,"id":"T","x":0,"y":0,"z":0})" << '\n'
     << b.text << '\n';
  try {
    read_jsonl(ss, "walk.jsonl");
    FAIL() << "accepted: " << b.text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "walk.jsonl");
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.field(), b.field);
    EXPECT_EQ(e.kind(), b.kind);
    const std::string prefix =
        std::string("walk.jsonl:3: ") + (*b.field ? std::string(b.field) + ": " : "");
    EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
    EXPECT_NE(e.rule().find(b.rule_part), std::string::npos) << e.what();
  }
}

#define R_ R"({"type":"range","t":0,"tag":"T","anchor":"A")"
INSTANTIATE_TEST_SUITE_P(
    Kinds, JsonlBadInput,
    ::testing::Values(
        BadLine{"Malformed", R_ R"(,"range_m":1)", "", "malformed", "malformed JSON"},
        BadLine{"NotObject", "[1,2]", "", "wrong-type", "JSON object"},
        BadLine{"UnknownField", R_ R"(,"range_m":1,"rang_m":2})", "rang_m", "unknown-field",
                "unknown field"},
        BadLine{"MissingField", R_ "}", "range_m", "missing-field", "missing"},
        BadLine{"MissingType", R"({"t":0})", "type", "missing-field", "missing"},
        BadLine{"WrongType", R_ R"(,"range_m":"1.5"})", "range_m", "wrong-type",
                "must be a number (got \"1.5\")"},
        BadLine{"BoolNumber", R_ R"(,"range_m":true})", "range_m", "wrong-type", "boolean"},
        BadLine{"NaN", R_ R"(,"range_m":NaN})", "range_m", "non-finite", "finite"},
        // A required field; an optional one (sigma_m) is read as missing (NonFiniteOptional...).
        BadLine{"Infinity", R_ R"(,"range_m":-Infinity,"sigma_m":1})", "range_m", "non-finite",
                "finite"},
        BadLine{"NullRequired", R_ R"(,"range_m":null})", "range_m", "wrong-type", "null"},
        BadLine{"NaNInRequiredArray",
                R"({"type":"imu","t":0,"id":"T","acc_mps2":[1,NaN,2],"gyro_rps":[1,2,3]})",
                "acc_mps2[1]", "non-finite", "finite"},
        BadLine{"HugeExponent", R_ R"(,"range_m":1e999})", "range_m", "non-finite", "1e999"},
        BadLine{"NegativeRange", R_ R"(,"range_m":-0.3})", "range_m", "out-of-range",
                "must be >= 0 (got -0.3)"},
        BadLine{"NegativeSigma", R_ R"(,"range_m":1,"sigma_m":-1e-3})", "sigma_m", "out-of-range",
                ">= 0"},
        BadLine{"EmptyId", R"({"type":"range","t":0,"tag":"","anchor":"A","range_m":1})", "tag",
                "bad-value", "empty"},
        BadLine{"ControlCharId", R"({"type":"range","t":0,"tag":"a\u0001","anchor":"A","range_m":1})",
                "tag", "bad-value", "control"},
        BadLine{"DuplicateKey", R_ R"(,"range_m":1,"range_m":2})", "range_m", "duplicate-field",
                "more than once"},
        BadLine{"UnknownType", R"({"type":"rnage","t":0})", "type", "unknown-type", "rnage"},
        BadLine{"TooDeep", R"({"type":"rx","t":[[[[[[[[[1]]]]]]]]]})", "", "malformed", "deeper"},
        BadLine{"TwrBadScheme",
                R"({"type":"twr","t":0,"initiator":"T","responder":"A","scheme":"xx","tx1":1,"rx1":2,"tx2":3,"rx2":4})",
                "scheme", "bad-value", "\"ss\" or \"ds\""},
        BadLine{"TwrDsWithoutTx3",
                R"({"type":"twr","t":0,"initiator":"T","responder":"A","scheme":"ds","tx1":1,"rx1":2,"tx2":3,"rx2":4,"rx3":6})",
                "tx3", "missing-field", "ds"},
        BadLine{"TwrSsWithRx3",
                R"({"type":"twr","t":0,"initiator":"T","responder":"A","scheme":"ss","tx1":1,"rx1":2,"tx2":3,"rx2":4,"rx3":6})",
                "rx3", "inconsistent", "ds"},
        BadLine{"FractionalTicks",
                R"({"type":"twr","t":0,"initiator":"T","responder":"A","scheme":"ss","tx1":1.5,"rx1":2,"tx2":3,"rx2":4})",
                "tx1", "wrong-type", "must be an integer (got 1.5)"},
        BadLine{"TicksOverflow",
                R"({"type":"rx","t":0,"rx":"T","tx":"A","seq":1,"tx_ticks":9223372036854775808,"rx_ticks":0})",
                "tx_ticks", "out-of-range", "64-bit"},
        BadLine{"RxStringPayload",
                R"({"type":"rx","t":0,"rx":"T","tx":"A","seq":1,"tx_ticks":1,"rx_ticks":0,"note":"x"})",
                "note", "unknown-field", "payload"},
        BadLine{"CirLengths",
                R"({"type":"cir","t":0,"tx":"A","rx":"T","fp_index":1,"re":[1,2],"im":[1]})", "im",
                "inconsistent", "as many"},
        BadLine{"CirNoTaps", R"({"type":"cir","t":0,"tx":"A","rx":"T","fp_index":1})", "re",
                "missing-field", "re and im, or mag"},
        BadLine{"CirReWithoutIm", R"({"type":"cir","t":0,"tx":"A","rx":"T","fp_index":1,"re":[1]})",
                "im", "missing-field", "with re"},
        BadLine{"CirEmptyMag", R"({"type":"cir","t":0,"tx":"A","rx":"T","fp_index":1,"mag":[]})",
                "mag", "out-of-range", "empty"},
        BadLine{"CirTapNotNumber",
                R"({"type":"cir","t":0,"tx":"A","rx":"T","fp_index":1,"mag":[1,"2"]})", "mag[1]",
                "wrong-type", "number"},
        BadLine{"ImuShortArray",
                R"({"type":"imu","t":0,"id":"T","acc_mps2":[1,2],"gyro_rps":[1,2,3]})", "acc_mps2",
                "wrong-type", "3 elements (got 2)"},
        BadLine{"PositionCovLength",
                R"({"type":"position","t":0,"id":"T","x":0,"y":0,"z":0,"cov":[1,0,0,1,0],"status":"ok","n_used":3})",
                "cov", "wrong-type", "6 numbers"},
        BadLine{"PositionNegativeVariance",
                R"({"type":"position","t":0,"id":"T","x":0,"y":0,"z":0,"cov":[1,0,0,-1,0,1],"status":"ok","n_used":3})",
                "cov[3]", "out-of-range", ">= 0"},
        BadLine{"PositionStatus",
                R"({"type":"position","t":0,"id":"T","x":0,"y":0,"z":0,"cov":[1,0,0,1,0,1],"status":"fine","n_used":3})",
                "status", "bad-value", "max-iterations"},
        BadLine{"TdoaSameAnchors",
                R"({"type":"tdoa","t":0,"tag":"T","anchor_a":"A","anchor_b":"A","ddiff_m":1})",
                "anchor_b", "inconsistent", "differ"}),
    [](const auto& info) { return std::string(info.param.name); });
#undef R_

// Issue 22 part 2: what a device log in JSON lines carries for a power reading that is not a
// number. Python's json.dumps writes the bare tokens NaN / -Infinity / Infinity (which strict
// JSON and nlohmann reject), JavaScript and nlohmann write null, some loggers a string "-inf"
// or "". For an optional field each is read as missing and counted per file and field; the
// record is kept. Before the fix the first line threw "rssi_dbm: must be finite".
TEST(Jsonl, NonFiniteNullOrEmptyOptionalIsMissingAndCounted) {
  std::stringstream ss;
  ss << R"({"type":"range","t":0,"tag":"T","anchor":"A","range_m":1,"rssi_dbm":-Infinity,"fp_dbm":NaN})" << '\n'
     << R"({"type":"range","t":1,"tag":"T","anchor":"A","range_m":2,"rssi_dbm":null,"fp_dbm":"-inf"})" << '\n'
     << R"({"type":"range","t":2,"tag":"T","anchor":"A","range_m":3,"rssi_dbm":"","sigma_m":Infinity})" << '\n'
     << R"({"type":"range","t":3,"tag":"T","anchor":"A","range_m":4,"rssi_dbm":-80.5,"fp_dbm":"nan"})" << '\n'
     << R"({"type":"position","t":4,"id":"T","x":0,"y":0,"z":0,"cov":[1,0,0,1,0,1],"status":"ok","n_used":3,"pdop":NaN})" << '\n'
     << R"({"type":"rx","t":5,"rx":"T","tx":"A","seq":1,"tx_ticks":1,"rx_ticks":2,"rssi_dbm":-Infinity,"m_tx":7})" << '\n'
     << R"({"type":"truth","t":6,"id":"T","x":0,"y":0,"z":0,"yaw_rad":null})" << '\n';
  ReadReport rep;
  const auto recs = read_jsonl(ss, "dev.jsonl", {}, &rep);  // strict: nothing to stop on
  ASSERT_EQ(recs.size(), 7u);
  for (int i = 0; i < 4; ++i) {
    const auto& r = std::get<RangeRecord>(recs[static_cast<std::size_t>(i)]);
    EXPECT_EQ(r.range_m, i + 1);
    EXPECT_EQ(r.rssi_dbm.has_value(), i == 3);
    EXPECT_FALSE(r.fp_dbm.has_value());
  }
  EXPECT_FALSE(std::get<RangeRecord>(recs[2]).sigma_m.has_value());
  EXPECT_FALSE(std::get<PositionRecord>(recs[4]).pdop.has_value());
  const auto& rx = std::get<RxRecord>(recs[5]);
  EXPECT_EQ(rx.payload.count("rssi_dbm"), 0u);
  EXPECT_EQ(rx.payload.at("m_tx"), 7);
  EXPECT_EQ(rep.missing("dev.jsonl", "rssi_dbm"), 4u);  // -Infinity, null, "", and the rx payload
  EXPECT_EQ(rep.missing("dev.jsonl", "fp_dbm"), 3u);
  EXPECT_EQ(rep.missing("dev.jsonl", "sigma_m"), 1u);
  EXPECT_EQ(rep.missing("dev.jsonl", "pdop"), 1u);
  EXPECT_EQ(rep.missing("dev.jsonl", "yaw_rad"), 1u);
  EXPECT_EQ(rep.missing_total(), 10u);
  EXPECT_EQ(rep.summary(),
            "read 7 lines: 7 records, 0 skipped; optional values read as missing: 3 fp_dbm, "
            "1 pdop, 4 rssi_dbm, 1 sigma_m, 1 yaw_rad in dev.jsonl");
  // Other strings stay errors, and a string in a required field is a type error.
  EXPECT_THROW(parse_jsonl_line(
                   R"({"type":"range","t":0,"tag":"T","anchor":"A","range_m":1,"rssi_dbm":"low"})", "f", 1),
               InputError);
  // A token that only looks like one inside a string is left alone.
  const auto ok = parse_jsonl_line(R"({"type":"range","t":0,"tag":"NaN","anchor":"-Infinity","range_m":1})", "f", 1);
  EXPECT_EQ(std::get<RangeRecord>(ok).anchor, "-Infinity");
}

// The optional integers and arrays (docs/formats.md): null or a bare NaN token is missing and
// counted; a string in an integer or a non-finite array element stays an error.
TEST(Jsonl, OptionalIntegersAndArraysNullIsMissingElementsStayStrict) {
  std::vector<std::string> missing;
  const auto c = parse_jsonl_line(
      R"({"type":"cir","t":0,"tx":"A","rx":"T","fp_index":1,"mag":[1,2],"rxpacc":NaN})", "f", 1,
      &missing);
  EXPECT_FALSE(std::get<CirRecord>(c).rxpacc.has_value());
  const auto m = parse_jsonl_line(
      R"({"type":"imu","t":0,"id":"T","acc_mps2":[1,2,3],"gyro_rps":[1,2,3],"mag_ut":null})", "f", 1,
      &missing);
  EXPECT_FALSE(std::get<ImuRecord>(m).mag_ut.has_value());
  EXPECT_EQ(missing, (std::vector<std::string>{"rxpacc", "mag_ut"}));
  EXPECT_THROW(parse_jsonl_line(
                   R"({"type":"cir","t":0,"tx":"A","rx":"T","fp_index":1,"mag":[1],"rxpacc":"nan"})", "f", 1),
               InputError);
  EXPECT_THROW(parse_jsonl_line(
                   R"({"type":"imu","t":0,"id":"T","acc_mps2":[1,2,3],"gyro_rps":[1,2,3],"mag_ut":[1,NaN,2]})", "f", 1),
               InputError);
}

// A last line cut short by the logger (no final newline, the object not closed) is dropped and
// counted as "truncated", strict too; CRLF line ends are read as LF.
TEST(Jsonl, TruncatedLastLineIsDroppedAndCountedCrlfRead) {
  std::stringstream ss;
  ss << R"({"type":"range","t":0,"tag":"T","anchor":"A","range_m":1})" << "\r\n"
     << R"({"type":"range","t":1,"tag":"T","anchor":"A","range_m":2})" << "\r\n"
     << R"({"type":"range","t":2,"tag":"T","anchor":"A","ran)";
  ReadReport rep;
  const auto recs = read_jsonl(ss, "cut.jsonl", {}, &rep);
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(rep.skipped, 1u);
  EXPECT_EQ(rep.skipped_by_kind["truncated"], 1u);
  ASSERT_EQ(rep.first_errors.size(), 1u);
  EXPECT_EQ(rep.first_errors[0].rfind("cut.jsonl:3: ", 0), 0u) << rep.first_errors[0];
  // A complete but bad last line is an ordinary error.
  std::stringstream bad;
  bad << R"({"type":"range","t":0,"tag":"T","anchor":"A","range_m":1})" << '\n'
      << R"({"type":"range","t":2,"tag":"T","anchor":"A","range_m":-1})";
  EXPECT_THROW(read_jsonl(bad, "bad.jsonl"), InputError);
}

TEST(Jsonl, MessageFormatMatchesTheDesignExample) {
  try {
    parse_jsonl_line(R"({"type":"range","t":0,"tag":"T","anchor":"A","range_m":-0.3})",
                     "walk.jsonl", 12);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "walk.jsonl:12: range_m: must be >= 0 (got -0.3)");
  }
}

TEST(Jsonl, EmptyInputIsAnError) {
  for (const char* text : {"", "\n\n", "# only a comment\n"}) {
    std::stringstream ss(text);
    try {
      read_jsonl(ss, "e.jsonl");
      FAIL() << "accepted " << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.kind(), "empty");
      EXPECT_EQ(e.line(), 0u);
      EXPECT_EQ(std::string(e.what()).rfind("e.jsonl: ", 0), 0u) << e.what();
    }
  }
}

TEST(Jsonl, MissingFileIsAnError) {
  try {
    read_jsonl(std::filesystem::path("/nonexistent/x.jsonl"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.kind(), "io");
  }
}

TEST(Jsonl, LenientSkipsAndCountsByKind) {
  std::stringstream ss;
  const char* good = R"({"type":"range","t":0,"tag":"T","anchor":"A","range_m":1})";
  ss << good << '\n'
     << R"({"type":"range","t":0,"tag":"T","anchor":"A","range_m":NaN})" << '\n'
     << good << '\n'
     << R"({"type":"range","t":0,"tag":"T","anchor":"A","range_m":1e400})" << '\n'
     << "{broken\n"
     << R"({"type":"range","t":0,"tag":"T","anchor":"A","range_m":1,"x":1})" << '\n'
     << R"({"type":"range","t":0,"tag":"T","anchor":"A","range_m":Infinity})" << '\n'
     << good << '\n';
  ReadReport rep;
  const auto recs = read_jsonl(ss, "l.jsonl", {.lenient = true}, &rep);
  EXPECT_EQ(recs.size(), 3u);
  EXPECT_EQ(rep.records, 3u);
  EXPECT_EQ(rep.skipped, 5u);
  EXPECT_EQ(rep.summary(), "read 8 lines: 3 records, 5 skipped (3 non-finite, 1 malformed, "
                           "1 unknown-field)");
  ASSERT_EQ(rep.first_errors.size(), 5u);
  EXPECT_EQ(rep.first_errors[0].rfind("l.jsonl:2: range_m: ", 0), 0u) << rep.first_errors[0];
  EXPECT_EQ(rep.record_lines, (std::vector<std::size_t>{1, 3, 8}));
}

TEST(Jsonl, LenientWithNothingValidIsStillAnError) {
  std::stringstream ss("{bad\n{bad\n");
  ReadReport rep;
  EXPECT_THROW(read_jsonl(ss, "x.jsonl", {.lenient = true}, &rep), InputError);
  EXPECT_EQ(rep.skipped, 2u);
}

TEST(Jsonl, StrictStopsAtTheFirstBadLine) {
  std::stringstream ss("{bad\n{bad\n");
  try {
    read_jsonl(ss, "x.jsonl");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 1u);
  }
}

}  // namespace
}  // namespace uwb::io
