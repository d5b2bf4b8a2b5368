// candump -l log lines: golden formatting, parse round trips for every frame kind, a table of
// malformed lines, the reader's line numbers, and can-utils' own log2long reading our output.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "hal/posix/candump.hpp"

namespace {

using visforce::TimeUs;

using namespace visforce::hal;
using namespace visforce::hal::posix;


std::vector<CanFrame> every_kind() {
  CanFrame rtr0 = make_frame(0x7FF, {});
  rtr0.can_id |= kCanRtrFlag;
  CanFrame rtr5 = make_frame(0x1234567u | kCanEffFlag, {});
  rtr5.can_id |= kCanRtrFlag;
  rtr5.len = 5;
  CanFrame err = make_frame(kCanErrFlag | kCanErrCrtl | kCanErrCnt, {0, kCanErrCrtlTxWarning, 0, 0, 0, 0, 97, 3});
  return {make_frame(0x000, {}),
          make_frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF}),
          make_frame(0x7FF, {1, 2, 3, 4, 5, 6, 7, 8}),
          make_frame(0x1FFFFFFFu | kCanEffFlag, {0xAA}),
          make_frame(0x00000001u | kCanEffFlag, {}),
          rtr0,
          rtr5,
          err};
}

TEST(Candump, GoldenLines) {
  const auto k = every_kind();
  EXPECT_EQ(format_candump_line(k[1], 1436509053850870, "can0"), "(1436509053.850870) can0 123#DEADBEEF");
  EXPECT_EQ(format_candump_line(k[0], 5, "vbus"), "(0000000000.000005) vbus 000#");
  EXPECT_EQ(format_candump_frame(k[2]), "7FF#0102030405060708");
  EXPECT_EQ(format_candump_frame(k[3]), "1FFFFFFF#AA");
  EXPECT_EQ(format_candump_frame(k[4]), "00000001#");
  EXPECT_EQ(format_candump_frame(k[5]), "7FF#R");
  EXPECT_EQ(format_candump_frame(k[6]), "01234567#R5");
  EXPECT_EQ(format_candump_frame(k[7]), "20000204#0008000000006103");
}

TEST(Candump, EveryFrameKindRoundTrips) {
  std::ostringstream out;
  CandumpWriter w(out, "vcan-test");
  TimeUs t = 1'700'000'000'000'000;
  for (const auto& f : every_kind()) w.write(f, t += 1234);
  std::istringstream in(out.str());
  CandumpReader r(in);
  t = 1'700'000'000'000'000;
  for (const auto& f : every_kind()) {
    const auto item = r.next();
    ASSERT_TRUE(item.has_value());
    ASSERT_TRUE(item->record.has_value()) << item->error;
    EXPECT_TRUE(same_frame(item->record->frame, f)) << format_candump_frame(f);
    EXPECT_EQ(item->record->time_us, t += 1234);
    EXPECT_EQ(item->record->iface, "vcan-test");
  }
  EXPECT_FALSE(r.next().has_value());
}

TEST(Candump, AcceptsWhatCandumpAndCanplayerAccept) {
  std::string err;
  auto r = parse_candump_line("(1.000001) can0 1ab#de.ad.be.ef", &err);
  ASSERT_TRUE(r.has_value()) << err;
  EXPECT_EQ(r->frame.can_id, 0x1ABu);
  EXPECT_EQ(r->frame.len, 4);
  EXPECT_EQ(r->time_us, 1'000'001);
  r = parse_candump_line("  (0000000002.500000)   vcan0   12345678#r   R", &err);
  ASSERT_TRUE(r.has_value()) << err;
  EXPECT_EQ(r->frame.can_id, 0x12345678u | kCanEffFlag | kCanRtrFlag);
  r = parse_candump_line("(3.000000) can1 001#11 T", &err);
  ASSERT_TRUE(r.has_value()) << err;
}

struct Bad {
  const char* line;
  const char* reason;
};

TEST(Candump, MalformedLinesSayWhy) {
  const Bad cases[] = {
      {"can0 123#11", "expected '(seconds.microseconds)'"},
      {"(1.000000 can0 123#11", "no ')'"},
      {"(1.0000 can0) 123#11", "6 decimals"},
      {"(1.00000a) can0 123#11", "not a number"},
      {"(.000000) can0 123#11", "6 decimals"},
      {"(1.000000)", "missing interface"},
      {"(1.000000) can0", "missing frame"},
      {"(1.000000) can0 12311", "no '#'"},
      {"(1.000000) can0 12#11", "3 (standard) or 8 (extended)"},
      {"(1.000000) can0 G23#11", "not hexadecimal"},
      {"(1.000000) can0 800#11", "above 0x7FF"},
      {"(1.000000) can0 40000000#11", "above 0x1FFFFFFF"},
      {"(1.000000) can0 123#112", "odd number"},
      {"(1.000000) can0 123#1122334455667788AA", "more than 8"},
      {"(1.000000) can0 123#ZZ", "not hexadecimal"},
      {"(1.000000) can0 123##011", "CAN FD"},
      {"(1.000000) can0 123#R9", "0..8"},
      {"(1.000000) can0 123#R12", "at most one"},
      {"(1.000000) can0 123#1122_5", "raw DLC"},
      {"(1.000000) can0 123#11 extra", "unexpected text"},
      {"(1.000000) can0 20000004#R", "remote"},
  };
  for (const Bad& b : cases) {
    std::string err;
    EXPECT_FALSE(parse_candump_line(b.line, &err).has_value()) << b.line;
    EXPECT_NE(err.find(b.reason), std::string::npos) << b.line << " -> " << err;
  }
}

TEST(Candump, ReaderReportsLineNumbersAndGoesOn) {
  std::istringstream in("(1.000000) a 001#01\n\n(x) a 002#\n(2.000000) a 003#03\ngarbage\n");
  CandumpReader r(in);
  auto i1 = r.next();
  auto i2 = r.next();
  auto i3 = r.next();
  auto i4 = r.next();
  ASSERT_TRUE(i1 && i2 && i3 && i4);
  EXPECT_TRUE(i1->record.has_value());
  EXPECT_EQ(i2->line, 3u);
  EXPECT_FALSE(i2->record.has_value());
  EXPECT_EQ(i3->line, 4u);
  EXPECT_EQ(i3->record->frame.can_id, 0x003u);
  EXPECT_EQ(i4->line, 5u);
  EXPECT_FALSE(i4->record.has_value());
  EXPECT_FALSE(r.next().has_value());
}

// can-utils reads what we write: log2long parses a candump log with the same parser canplayer uses.
TEST(Candump, CanUtilsLog2LongReadsOurLog) {
  if (std::system("command -v log2long >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "log2long (Debian package can-utils) is not installed";
  }
  const std::string path = ::testing::TempDir() + "visforce_candump_interop.log";
  {
    std::ofstream out(path);
    CandumpWriter w(out, "vcan0");
    TimeUs t = 1'000'000;
    for (const auto& f : every_kind()) w.write(f, t += 1000);
  }
  FILE* p = ::popen(("log2long < " + path).c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::vector<std::string> lines;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) lines.emplace_back(buf);
  ASSERT_EQ(::pclose(p), 0);
  ASSERT_EQ(lines.size(), every_kind().size());
  EXPECT_NE(lines[1].find("123   [4]  DE AD BE EF"), std::string::npos) << lines[1];
  EXPECT_NE(lines[3].find("1FFFFFFF   [1]  AA"), std::string::npos) << lines[3];
  EXPECT_NE(lines[5].find("remote request"), std::string::npos) << lines[5];
  EXPECT_NE(lines[6].find("01234567   [5]  remote request"), std::string::npos) << lines[6];
  EXPECT_NE(lines[7].find("ERRORFRAME"), std::string::npos) << lines[7];
  std::remove(path.c_str());
}

}  // namespace
