#include "core/status.hpp"

namespace visforce {

const char* to_string(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::invalid_argument: return "invalid_argument";
    case Status::ill_conditioned: return "ill_conditioned";
    case Status::singular: return "singular";
    case Status::out_of_range: return "out_of_range";
    case Status::capacity_exceeded: return "capacity_exceeded";
    case Status::not_ready: return "not_ready";
    case Status::stale: return "stale";
    case Status::timeout: return "timeout";
    case Status::not_found: return "not_found";
    case Status::io_error: return "io_error";
  }
  return "unknown_status";
}

}  // namespace visforce
