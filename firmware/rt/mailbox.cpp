#include "rt/latest_mailbox.hpp"
#include "rt/spsc_ring.hpp"

namespace visforce::rt {

const char* to_string(ReadStatus s) {
  switch (s) {
    case ReadStatus::no_data: return "no_data";
    case ReadStatus::new_data: return "new_data";
    case ReadStatus::unchanged: return "unchanged";
    case ReadStatus::stale: return "stale";
  }
  return "unknown_read_status";
}

// Instantiated here so that every member compiles under the firmware rules on every target
// (the header check only compiles what the headers themselves use).
template class LatestMailbox<Wrench>;
template class SpscRing<Wrench, 8>;

}  // namespace visforce::rt
