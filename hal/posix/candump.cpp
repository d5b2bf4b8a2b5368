#include "hal/posix/candump.hpp"

#include <cctype>
#include <cstdio>
#include <istream>
#include <ostream>

namespace visforce::hal::posix {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool parse_hex(std::string_view s, std::uint32_t& out) {
  out = 0;
  if (s.empty()) return false;
  for (char c : s) {
    const int v = hex_value(c);
    if (v < 0) return false;
    out = (out << 4) | static_cast<std::uint32_t>(v);
  }
  return true;
}

bool fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

}  // namespace

std::string format_candump_frame(const CanFrame& f) {
  std::string s;
  char id[16];
  if (f.is_error()) {
    std::snprintf(id, sizeof id, "%08X", f.can_id & (kCanErrMask | kCanErrFlag));
  } else if (f.is_extended()) {
    std::snprintf(id, sizeof id, "%08X", f.can_id & kCanEffMask);
  } else {
    std::snprintf(id, sizeof id, "%03X", f.can_id & kCanSffMask);
  }
  s += id;
  s += '#';
  if (f.is_rtr() && !f.is_error()) {
    s += 'R';
    if (f.len > 0 && f.len <= kCanMaxLen) s += kHex[f.len];
    return s;
  }
  for (std::uint8_t i = 0; i < f.len && i < kCanMaxLen; ++i) {
    s += kHex[f.data[i] >> 4];
    s += kHex[f.data[i] & 0xF];
  }
  return s;
}

std::string format_candump_line(const CanFrame& frame, TimeUs time_us, std::string_view iface) {
  const TimeUs t = time_us < 0 ? 0 : time_us;
  char stamp[40];
  std::snprintf(stamp, sizeof stamp, "(%010lld.%06lld) ", static_cast<long long>(t / 1'000'000),
                static_cast<long long>(t % 1'000'000));
  std::string s = stamp;
  s += iface;
  s += ' ';
  s += format_candump_frame(frame);
  return s;
}

std::optional<CanFrame> parse_candump_frame(std::string_view text, std::string* error) {
  CanFrame f;
  const std::size_t hash = text.find('#');
  if (hash == std::string_view::npos) {
    fail(error, "no '#' between identifier and data");
    return std::nullopt;
  }
  std::uint32_t id = 0;
  if (!parse_hex(text.substr(0, hash), id)) {
    fail(error, "identifier is not hexadecimal");
    return std::nullopt;
  }
  if (hash == 3) {
    f.can_id = id;  // 3 digits: at most 0xFFF
    if (id > kCanSffMask) {
      fail(error, "standard identifier above 0x7FF");
      return std::nullopt;
    }
  } else if (hash == 8) {
    if ((id & kCanErrFlag) != 0u) {
      if ((id & (kCanEffFlag | kCanRtrFlag)) != 0u) {
        fail(error, "error frame with EFF/RTR bits");
        return std::nullopt;
      }
      f.can_id = id;
    } else if ((id & ~kCanEffMask) != 0u) {
      fail(error, "extended identifier above 0x1FFFFFFF");
      return std::nullopt;
    } else {
      f.can_id = id | kCanEffFlag;
    }
  } else {
    fail(error, "identifier must have 3 (standard) or 8 (extended) hex digits");
    return std::nullopt;
  }
  std::string_view rest = text.substr(hash + 1);
  if (!rest.empty() && rest[0] == '#') {
    fail(error, "CAN FD frames ('##') are not supported");
    return std::nullopt;
  }
  if (!rest.empty() && (rest[0] == 'R' || rest[0] == 'r')) {
    if (f.is_error()) {
      fail(error, "error frames cannot be remote frames");
      return std::nullopt;
    }
    f.can_id |= kCanRtrFlag;
    rest.remove_prefix(1);
    if (rest.size() > 1) {
      fail(error, "remote frame takes at most one length digit");
      return std::nullopt;
    }
    if (rest.size() == 1) {
      const int len = hex_value(rest[0]);
      if (len < 0 || len > kCanMaxLen) {
        fail(error, "remote frame length must be 0..8");
        return std::nullopt;
      }
      f.len = static_cast<std::uint8_t>(len);
    }
    return f;
  }
  std::uint8_t n = 0;
  std::size_t i = 0;
  while (i < rest.size()) {
    if (rest[i] == '.') {
      ++i;
      continue;
    }
    if (rest[i] == '_') {
      fail(error, "raw DLC suffixes ('_') are not supported");
      return std::nullopt;
    }
    if (i + 1 >= rest.size()) {
      fail(error, "odd number of hex digits in the data");
      return std::nullopt;
    }
    const int hi = hex_value(rest[i]);
    const int lo = hex_value(rest[i + 1]);
    if (hi < 0 || lo < 0) {
      fail(error, "data is not hexadecimal");
      return std::nullopt;
    }
    if (n == kCanMaxLen) {
      fail(error, "more than 8 data bytes");
      return std::nullopt;
    }
    f.data[n++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  f.len = n;
  return f;
}

std::optional<CandumpRecord> parse_candump_line(std::string_view line, std::string* error) {
  auto trim_left = [](std::string_view s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
    return s;
  };
  std::string_view s = trim_left(line);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  if (s.empty() || s[0] != '(') {
    fail(error, "expected '(seconds.microseconds)' at the start");
    return std::nullopt;
  }
  const std::size_t close = s.find(')');
  if (close == std::string_view::npos) {
    fail(error, "no ')' after the time stamp");
    return std::nullopt;
  }
  const std::string_view stamp = s.substr(1, close - 1);
  const std::size_t dot = stamp.find('.');
  if (dot == std::string_view::npos || dot == 0 || stamp.size() - dot - 1 != 6) {
    fail(error, "time stamp must be seconds.microseconds with 6 decimals");
    return std::nullopt;
  }
  long long sec = 0;
  long long usec = 0;
  for (std::size_t i = 0; i < stamp.size(); ++i) {
    if (i == dot) continue;
    const char c = stamp[i];
    if (c < '0' || c > '9') {
      fail(error, "time stamp is not a number");
      return std::nullopt;
    }
    if (i < dot) {
      if (sec > 9'000'000'000'000LL) {
        fail(error, "time stamp too large");
        return std::nullopt;
      }
      sec = sec * 10 + (c - '0');
    } else {
      usec = usec * 10 + (c - '0');
    }
  }
  s = trim_left(s.substr(close + 1));
  const std::size_t sp = s.find_first_of(" \t");
  if (sp == std::string_view::npos) {
    fail(error, s.empty() ? "missing interface and frame" : "missing frame after the interface");
    return std::nullopt;
  }
  CandumpRecord r;
  r.iface = std::string(s.substr(0, sp));
  s = trim_left(s.substr(sp));
  const std::size_t end = s.find_first_of(" \t");
  const std::string_view frame_text = s.substr(0, end);
  if (end != std::string_view::npos) {
    const std::string_view tail = trim_left(s.substr(end));
    if (tail != "R" && tail != "T") {
      fail(error, "unexpected text after the frame");
      return std::nullopt;
    }
  }
  auto f = parse_candump_frame(frame_text, error);
  if (!f) return std::nullopt;
  r.frame = *f;
  r.time_us = sec * 1'000'000 + usec;
  r.frame.timestamp_us = r.time_us;
  return r;
}

void CandumpWriter::write(const CanFrame& frame, TimeUs time_us) {
  out_ << format_candump_line(frame, time_us, iface_) << '\n';
  ++lines_;
}

std::optional<CandumpReader::Item> CandumpReader::next() {
  std::string line;
  while (std::getline(in_, line)) {
    ++line_;
    bool blank = true;
    for (char c : line) blank = blank && std::isspace(static_cast<unsigned char>(c));
    if (blank) continue;
    Item item;
    item.line = line_;
    item.record = parse_candump_line(line, &item.error);
    return item;
  }
  return std::nullopt;
}

}  // namespace visforce::hal::posix
