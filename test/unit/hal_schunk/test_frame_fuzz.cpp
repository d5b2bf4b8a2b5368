// The fuzz harness under the normal presets: many seeded random and mutated frame sequences, and
// the seed corpus of the libFuzzer target. Any invariant violation aborts the test binary.
#include <gtest/gtest.h>

#include <cstdlib>
#include <initializer_list>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "hal/posix/can_faults.hpp"
#include "schunk_fuzz_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

using visforce::hal::schunk::SchunkStatus;
using visforce::test::run_schunk_frames;

void append_frame(std::vector<std::uint8_t>& out, std::uint16_t id, std::initializer_list<std::uint8_t> data) {
  out.push_back(0);  // command: a frame follows
  out.push_back(0);  // flags
  out.push_back(static_cast<std::uint8_t>(id >> 8));
  out.push_back(static_cast<std::uint8_t>(id));
  out.push_back(static_cast<std::uint8_t>(data.size()));
  for (auto b : data) out.push_back(b);
}

std::vector<std::uint8_t> valid_sequence(int cycles) {
  std::vector<std::uint8_t> s = {1};  // run the start-up first
  for (int k = 0; k < cycles; ++k) {
    s.push_back(2);                     // cycle: request
    s.push_back(3 | (20 << 2));         // 4.2 ms later
    append_frame(s, 0x200, {0, 0, 0, static_cast<std::uint8_t>(k), 0, 2, 0, 3});
    append_frame(s, 0x201, {0, 4, 0, 5, 0, 6});
    s.push_back(1);                     // poll
    s.push_back(3 | (25 << 2));
  }
  return s;
}

TEST(SchunkFrameFuzz, ValidSequenceGivesGoodSamples) {
  const auto seq = valid_sequence(12);
  const auto out = run_schunk_frames(seq.data(), seq.size());
  EXPECT_TRUE(out.running);
  EXPECT_EQ(out.samples, 12u);
  // The harness reads the sample 100 ms after the last reply: good, but stale.
  EXPECT_EQ(out.status, SchunkStatus::stale);
}

TEST(SchunkFrameFuzz, RandomSequencesKeepTheInvariants) {
  visforce::hal::posix::FaultRng rng(0x5C4);
  int named = 0;
  for (int n = 0; n < 3000; ++n) {
    std::vector<std::uint8_t> seq(rng.next() % 300);
    for (auto& b : seq) b = static_cast<std::uint8_t>(rng.next());
    if (!seq.empty() && n % 2 == 0) seq[0] |= 1;  // half of them in the running phase
    const auto out = run_schunk_frames(seq.data(), seq.size());
    named += std::strcmp(visforce::hal::schunk::to_string(out.status), "unknown_schunk_status") != 0;
  }
  EXPECT_EQ(named, 3000);
}

TEST(SchunkFrameFuzz, MutatedValidTrafficKeepsTheInvariants) {
  visforce::hal::posix::FaultRng rng(77);
  const auto base = valid_sequence(10);
  std::array<int, 32> statuses{};
  for (int n = 0; n < 3000; ++n) {
    auto seq = base;
    const int edits = 1 + static_cast<int>(rng.next() % 6);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = 1 + rng.next() % (seq.size() - 1);
      switch (rng.next() % 4) {
        case 0: seq[at] ^= static_cast<std::uint8_t>(1u << (rng.next() % 8)); break;
        case 1: seq[at] = static_cast<std::uint8_t>(rng.next()); break;
        case 2: seq.erase(seq.begin() + static_cast<std::ptrdiff_t>(at)); break;
        default: seq.insert(seq.begin() + static_cast<std::ptrdiff_t>(at), static_cast<std::uint8_t>(rng.next())); break;
      }
    }
    const auto out = run_schunk_frames(seq.data(), seq.size());
    ++statuses[static_cast<std::size_t>(out.status)];
  }
  // Mutations must reach several distinct named outcomes, not just one.
  int distinct = 0;
  for (int c : statuses) distinct += c > 0;
  EXPECT_GE(distinct, 4);
}

TEST(SchunkFrameFuzz, SeedCorpusReplays) {
  const char* src = std::getenv("VISFORCE_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  const std::filesystem::path dir = std::filesystem::path(src) / "test/fuzz/corpus/schunk_frames";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(LLVMFuzzerTestOneInput(bytes.data(), bytes.size()), 0) << entry.path();
    ++files;
  }
  EXPECT_GE(files, 5);
}

}  // namespace
