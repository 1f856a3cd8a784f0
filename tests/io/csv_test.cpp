// CSV codec: exact round trips of every record type (one file per type), the written header
// and cells, quoting, column order, rx payload columns, and one test per kind of bad input
// checking that the message names file, line and field.
#include <gtest/gtest.h>

#include <map>
#include <sstream>

#include "../../fuzz/record_equal.hpp"
#include "samples.hpp"
#include "uwb/io/csv.hpp"

namespace uwb::io {
namespace {

using uwb::testing::same;

std::vector<Record> read_text(const std::string& text, std::string_view type,
                              const ReadOptions& opts = {}, ReadReport* rep = nullptr,
                              std::string_view file = "t.csv") {
  std::stringstream ss(text);
  return read_csv(ss, file, type, opts, rep);
}

TEST(Csv, EveryRecordTypeRoundTripsExactly) {
  std::map<std::string_view, std::vector<Record>> by_type;
  for (const Record& r : uwb::testing::sample_records()) by_type[record_type(r)].push_back(r);
  ASSERT_EQ(by_type.size(), kRecordTypes.size());
  for (const auto& [type, recs] : by_type) {
    SCOPED_TRACE(std::string(type));
    std::stringstream ss;
    // rx: the first sample has payload keys, the second none (written as empty cells).
    CsvWriter w(ss, type);
    for (const Record& r : recs) w.write(r);
    const std::string text = ss.str();
    const auto back = read_text(text, type);
    ASSERT_EQ(back.size(), recs.size()) << text;
    for (std::size_t i = 0; i < recs.size(); ++i) EXPECT_TRUE(same(recs[i], back[i])) << text;
  }
}

TEST(Csv, WritesHeaderEmptyOptionalsAndQuotes) {
  std::stringstream ss;
  CsvWriter w(ss, "range");
  w.write(RangeRecord{.t = 0.5, .tag = "T,1", .anchor = "A\"0", .range_m = 1.25, .fp_dbm = -90});
  EXPECT_EQ(ss.str(),
            "t,tag,anchor,range_m,sigma_m,rssi_dbm,fp_dbm,seq\n"
            "0.5,\"T,1\",\"A\"\"0\",1.25,,,-90,\n");
}

TEST(Csv, PositionCovIsSixColumnsAndArraysAreSpaceSeparated) {
  std::stringstream ss;
  CsvWriter w(ss, "position");
  PositionRecord p{.t = 1, .id = "T", .status = "ok", .n_used = 4};
  p.cov << 1, 2, 3, 4, 5, 6;
  w.write(p);
  EXPECT_EQ(ss.str(),
            "t,id,x,y,z,cov_xx,cov_xy,cov_xz,cov_yy,cov_yz,cov_zz,status,n_used,pdop\n"
            "1,T,0,0,0,1,2,3,4,5,6,ok,4,\n");
  std::stringstream si;
  CsvWriter wi(si, "imu");
  wi.write(ImuRecord{.t = 0, .id = "T", .acc_mps2 = {1, 2, 3}, .gyro_rps = {0.5, 0, -1}});
  EXPECT_EQ(si.str(), "t,id,acc_mps2,gyro_rps,mag_ut\n0,T,1 2 3,0.5 0 -1,\n");
}

TEST(Csv, ColumnsInAnyOrderOptionalColumnsMayBeAbsentSpacesTrimmed) {
  const auto recs = read_text("range_m, anchor ,tag,t\r\n 2.5 ,A0,T1,0.25\r\n\n", "range");
  ASSERT_EQ(recs.size(), 1u);
  const auto& r = std::get<RangeRecord>(recs[0]);
  EXPECT_EQ(r.range_m, 2.5);
  EXPECT_EQ(r.anchor, "A0");
  EXPECT_EQ(r.t, 0.25);
  EXPECT_FALSE(r.sigma_m);
}

TEST(Csv, CrlfLineEndsAfterAQuotedCell) {
  const auto recs = read_text("t,tag,anchor,range_m\r\n0,T,\"A,0\",1\r\n0,T,A,\"2\"\r\n", "range");
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(std::get<RangeRecord>(recs[0]).anchor, "A,0");
  EXPECT_EQ(std::get<RangeRecord>(recs[1]).range_m, 2.0);
}

TEST(Csv, Utf8ByteOrderMarkBeforeTheHeaderIsIgnored) {
  EXPECT_EQ(read_text("\xEF\xBB\xBFt,id,x,y,z\n0,T,1,2,3\n", "truth").size(), 1u);
}

TEST(Csv, TypeComesFromTheFileNameWhenNotGiven) {
  const std::string text = "t,id,x,y,z\n0,T,1,2,3\n";
  EXPECT_EQ(read_text(text, "", {}, nullptr, "walk.truth.csv").at(0).index(), 6u);
  EXPECT_EQ(read_text(text, "", {}, nullptr, "/d/truth.csv").at(0).index(), 6u);
  try {
    read_text(text, "", {}, nullptr, "walk.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.kind(), "unknown-type");
    EXPECT_NE(std::string(e.what()).find("walk.csv: unknown record type \"walk\""), std::string::npos);
  }
}

TEST(Csv, OptionalTypeColumnMustMatch) {
  EXPECT_EQ(read_text("type,t,id,x,y,z\ntruth,0,T,1,2,3\n", "truth").size(), 1u);
  EXPECT_THROW(read_text("type,t,id,x,y,z\nrange,0,T,1,2,3\n", "truth"), InputError);
}

TEST(Csv, RxExtraColumnsArePayloadAndEmptyCellsAbsent) {
  const auto recs = read_text(
      "t,rx,tx,seq,tx_ticks,rx_ticks,m_tx,m_rx\n0,T,A,1,10,20,5.5,\n1,T,A,2,11,21,,7\n", "rx");
  ASSERT_EQ(recs.size(), 2u);
  const auto& a = std::get<RxRecord>(recs[0]);
  const auto& b = std::get<RxRecord>(recs[1]);
  EXPECT_EQ(a.payload, (RxPayload{{"m_tx", 5.5}}));
  EXPECT_EQ(b.payload, (RxPayload{{"m_rx", 7}}));
  // A writer with the columns fixed up front writes both; one without rejects a new key.
  std::stringstream ss;
  CsvWriter w(ss, "rx", {"m_rx", "m_tx"});
  for (const auto& r : recs) w.write(r);
  const auto back = read_text(ss.str(), "rx");
  EXPECT_TRUE(same(back[0], recs[0]) && same(back[1], recs[1])) << ss.str();
  std::stringstream s2;
  CsvWriter w2(s2, "rx");
  w2.write(recs[0]);
  EXPECT_THROW(w2.write(recs[1]), std::invalid_argument);
}

TEST(Csv, WriterRejectsOtherTypesAndUnknownTypes) {
  std::stringstream ss;
  CsvWriter w(ss, "range");
  EXPECT_THROW(w.write(TruthRecord{.id = "T"}), std::invalid_argument);
  EXPECT_THROW(CsvWriter(ss, "nope"), std::invalid_argument);
  EXPECT_THROW(CsvWriter(ss, "rx", {"seq"}), std::invalid_argument);
}

// A bad file: the error must name t.csv, the line and the field, with the given kind.
struct BadCsv {
  const char* name;
  const char* type;
  const char* text;
  std::size_t line;
  const char* field;
  const char* kind;
  const char* rule_part;
};

class CsvBadInput : public ::testing::TestWithParam<BadCsv> {};

TEST_P(CsvBadInput, NamesFileLineFieldAndRule) {
  const BadCsv& b = GetParam();
  try {
    read_text(b.text, b.type);
    FAIL() << "accepted: " << b.text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "t.csv");
    EXPECT_EQ(e.line(), b.line);
    EXPECT_EQ(e.field(), b.field);
    EXPECT_EQ(e.kind(), b.kind);
    std::string prefix = "t.csv";
    if (b.line) prefix += ":" + std::to_string(b.line);
    prefix += ": ";
    if (*b.field) prefix += std::string(b.field) + ": ";
    EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
    EXPECT_NE(e.rule().find(b.rule_part), std::string::npos) << e.what();
  }
}

#define H_ "t,tag,anchor,range_m,sigma_m\n0,T,A,1,\n"
INSTANTIATE_TEST_SUITE_P(
    Kinds, CsvBadInput,
    ::testing::Values(
        BadCsv{"TooFewCells", "range", H_ "0,T,A\n", 3, "", "malformed", "expected 5 cells, got 3"},
        BadCsv{"TooManyCells", "range", H_ "0,T,A,1,,9\n", 3, "", "malformed", "got 6"},
        BadCsv{"UnterminatedQuote", "range", H_ "0,\"T,A,1,\n", 3, "", "malformed", "unterminated"},
        BadCsv{"StrayQuote", "range", H_ "0,T\"x,A,1,\n", 3, "", "malformed", "stray quote"},
        BadCsv{"TextAfterQuote", "range", H_ "0,\"T\"x,A,1,\n", 3, "", "malformed", "after"},
        BadCsv{"UnknownColumn", "range", "t,tag,anchor,range_m,rang_m\n0,T,A,1,2\n", 1, "rang_m",
               "unknown-field", "unknown column"},
        BadCsv{"MissingColumn", "range", "t,tag,range_m\n0,T,1\n", 1, "anchor", "missing-field",
               "required column"},
        BadCsv{"DuplicateColumn", "range", "t,tag,anchor,range_m,t\n0,T,A,1,0\n", 1, "t",
               "duplicate-field", "more than once"},
        BadCsv{"EmptyColumnName", "range", "t,tag,,anchor,range_m\n0,T,,A,1\n", 1, "", "malformed",
               "column 3"},
        BadCsv{"EmptyRequiredCell", "range", H_ "0,T,A,,\n", 3, "range_m", "missing-field",
               "empty cell"},
        BadCsv{"NotANumber", "range", H_ "0,T,A,abc,\n", 3, "range_m", "wrong-type",
               "must be a number (got \"abc\")"},
        BadCsv{"NaN", "range", H_ "0,T,A,nan,\n", 3, "range_m", "non-finite", "finite"},
        BadCsv{"Inf", "range", H_ "inf,T,A,1,\n", 3, "t", "non-finite", "finite"},
        BadCsv{"HugeExponent", "range", H_ "0,T,A,1e999,\n", 3, "range_m", "non-finite", "range"},
        BadCsv{"NegativeRange", "range", H_ "0,T,A,-0.3,\n", 3, "range_m", "out-of-range",
               "must be >= 0 (got -0.3)"},
        BadCsv{"NegativeSigma", "range", H_ "0,T,A,1,-2\n", 3, "sigma_m", "out-of-range", ">= 0"},
        BadCsv{"FractionalTicks", "twr",
               "t,initiator,responder,scheme,tx1,rx1,tx2,rx2\n0,T,A,ss,1.5,2,3,4\n", 2, "tx1",
               "wrong-type", "must be an integer (got \"1.5\")"},
        BadCsv{"DsWithoutRx3", "twr",
               "t,initiator,responder,scheme,tx1,rx1,tx2,rx2,tx3,rx3\n0,T,A,ds,1,2,3,4,5,\n", 2,
               "rx3", "missing-field", "ds"},
        BadCsv{"RxPayloadNotNumber", "rx", "t,rx,tx,seq,tx_ticks,rx_ticks,m\n0,T,A,1,2,3,x\n", 2,
               "m", "wrong-type", "number"},
        BadCsv{"ImuArrayLength", "imu", "t,id,acc_mps2,gyro_rps\n0,T,1 2 3 4,1 2 3\n", 2,
               "acc_mps2", "wrong-type", "3 elements (got 4)"},
        BadCsv{"CirTapNaN", "cir", "t,tx,rx,fp_index,mag\n0,A,T,1,1 nan\n", 2, "mag[1]",
               "non-finite", "finite"},
        BadCsv{"PositionStatus", "position",
               "t,id,x,y,z,cov_xx,cov_xy,cov_xz,cov_yy,cov_yz,cov_zz,status,n_used\n"
               "0,T,0,0,0,1,0,0,1,0,1,great,3\n", 2, "status", "bad-value", "unknown status"},
        BadCsv{"PositionMissingCovColumn", "position",
               "t,id,x,y,z,cov_xx,cov_xy,cov_xz,cov_yy,cov_yz,status,n_used\n"
               "0,T,0,0,0,1,0,0,1,0,ok,3\n", 1, "cov_zz", "missing-field", "required column"},
        BadCsv{"UnknownTypeArgument", "ranges", H_, 0, "", "unknown-type", "ranges"},
        BadCsv{"EmptyFile", "range", "\n\n", 0, "", "empty", "no header"},
        BadCsv{"HeaderOnly", "range", "t,tag,anchor,range_m\n", 0, "", "empty", "no records"}),
    [](const auto& info) { return std::string(info.param.name); });
#undef H_

TEST(Csv, LenientSkipsBadRowsButNotABadHeader) {
  ReadReport rep;
  const auto recs = read_text("t,tag,anchor,range_m\n0,T,A,1\n0,T,A\n0,T,A,nan\n1,T,A,2\n", "range",
                              {.lenient = true}, &rep);
  EXPECT_EQ(recs.size(), 2u);
  EXPECT_EQ(rep.summary(), "read 5 lines: 2 records, 2 skipped (1 malformed, 1 non-finite)");
  EXPECT_EQ(rep.record_lines, (std::vector<std::size_t>{2, 5}));
  EXPECT_THROW(read_text("t,tag,anchor,rang_m\n0,T,A,1\n", "range", {.lenient = true}), InputError);
}

}  // namespace
}  // namespace uwb::io
