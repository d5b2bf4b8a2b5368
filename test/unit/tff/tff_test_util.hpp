#pragma once
// Helpers shared by the tff tests: reading program files, parsing into heap-held Programs
// (a Program is ~45 KB), printing to std::string.

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "tff/print.hpp"
#include "tff/task_parser.hpp"

namespace visforce::tff::test {

inline std::string source_dir() {
  const char* d = std::getenv("VISFORCE_SOURCE_DIR");
  return d ? d : ".";
}

inline std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  EXPECT_TRUE(f.good()) << "cannot open " << path;
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

inline std::string program_path(const std::string& name) {
  return source_dir() + "/test/unit/tff/programs/" + name;
}

struct Parsed {
  std::unique_ptr<Program> program = std::make_unique<Program>();
  ParseError error;
  bool ok = false;
};

inline Parsed parse_text(const std::string& text) {
  Parsed p;
  p.ok = parse_program(text.data(), text.size(), *p.program, p.error);
  return p;
}

inline std::string printed(const Program& p, bool ascii = false) {
  static char buffer[1 << 17];
  TextSink sink(buffer, sizeof buffer);
  PrintOptions o;
  o.ascii = ascii;
  print_program(p, sink, o);
  EXPECT_FALSE(sink.truncated());
  return sink.c_str();
}

inline std::string printed(Axis a, const DirectionSpec& d) {
  FixedText<512> t;
  print_direction(a, d, t);
  return t.c_str();
}

}  // namespace visforce::tff::test
