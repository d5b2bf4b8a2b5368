// libFuzzer target: arbitrary byte strings become CAN frame sequences and driver calls for the
// SCHUNK NETCANOEM decoders and driver (format: test/unit/hal_schunk/schunk_fuzz_harness.hpp).
// Link with visforce_hal_schunk (and visforce_core). Seeds: test/fuzz/corpus/schunk_frames/.
// fuzz-deps: visforce_hal_schunk
#include <cstddef>
#include <cstdint>

#include "../unit/hal_schunk/schunk_fuzz_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  visforce::test::run_schunk_frames(data, size);
  return 0;
}
