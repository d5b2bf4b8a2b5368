#pragma once
// can-utils log format, as `candump -l` writes it and `canplayer` reads it:
//
//     (1436509053.850870) can0 123#DEADBEEF
//     (1436509053.851000) can0 12345678#R
//     (1436509053.851200) can0 20000080#0000000000000000
//
// time in seconds with exactly six decimals; interface; the frame: 3 hex digits = standard id,
// 8 hex digits = extended id (or an error frame when the CAN_ERR_FLAG bit 0x20000000 is set in
// them), '#', then up to 8 data bytes in hex (optionally '.'-separated) or 'R' with an optional
// length digit for a remote frame. CAN FD ('##') and raw DLC suffixes ('_') are not supported.
// A trailing direction token (R or T, `candump -x`) is accepted and ignored.
//
// Used by `visforce can dump/play` and by the emulator's can.log.

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>

#include "visforce/hal/can_frame.hpp"
#include "visforce/hal/clock.hpp"

namespace visforce::hal::posix {

struct CandumpRecord {
  TimeUs time_us = 0;  ///< microseconds (epoch time for live dumps, simulated time in the emulator)
  std::string iface;
  CanFrame frame;
};

/// "(ssssssssss.uuuuuu) iface ID#DATA" without a newline. Negative times print as 0.
std::string format_candump_line(const CanFrame& frame, TimeUs time_us, std::string_view iface);
/// The frame part only ("123#DEADBEEF").
std::string format_candump_frame(const CanFrame& frame);

/// Parses one log line; on failure returns nullopt and says why in `error`.
std::optional<CandumpRecord> parse_candump_line(std::string_view line, std::string* error);
/// Parses the frame part ("123#DEADBEEF").
std::optional<CanFrame> parse_candump_frame(std::string_view text, std::string* error);

class CandumpWriter {
 public:
  CandumpWriter(std::ostream& out, std::string iface) : out_(out), iface_(std::move(iface)) {}
  void write(const CanFrame& frame, TimeUs time_us);
  std::uint64_t lines() const { return lines_; }

 private:
  std::ostream& out_;
  std::string iface_;
  std::uint64_t lines_ = 0;
};

/// Reads a log line by line. Blank lines are skipped; a malformed line yields an error with its
/// line number and reading goes on with the next line.
class CandumpReader {
 public:
  explicit CandumpReader(std::istream& in) : in_(in) {}
  struct Item {
    std::optional<CandumpRecord> record;  ///< set for a good line
    std::size_t line = 0;                 ///< 1-based line number
    std::string error;                    ///< set for a malformed line
  };
  /// The next non-blank line, or nullopt at the end of the input.
  std::optional<Item> next();

 private:
  std::istream& in_;
  std::size_t line_ = 0;
};

}  // namespace visforce::hal::posix
