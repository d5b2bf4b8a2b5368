#include "tff/task_parser.hpp"

#include "tff/text.hpp"

namespace visforce::tff {

const char* to_string(ParseErrorCode c) {
  switch (c) {
    case ParseErrorCode::ok: return "ok";
    case ParseErrorCode::input_too_large: return "input_too_large";
    case ParseErrorCode::unexpected_character: return "unexpected_character";
    case ParseErrorCode::expected_block: return "expected_block";
    case ParseErrorCode::wrong_keyword_case: return "wrong_keyword_case";
    case ParseErrorCode::bad_title: return "bad_title";
    case ParseErrorCode::expected_token: return "expected_token";
    case ParseErrorCode::unknown_keyword: return "unknown_keyword";
    case ParseErrorCode::expected_number: return "expected_number";
    case ParseErrorCode::bad_number: return "bad_number";
    case ParseErrorCode::expected_unit: return "expected_unit";
    case ParseErrorCode::wrong_unit: return "wrong_unit";
    case ParseErrorCode::value_not_positive: return "value_not_positive";
    case ParseErrorCode::duplicate: return "duplicate";
    case ParseErrorCode::missing_relation: return "missing_relation";
    case ParseErrorCode::invalid_combination: return "invalid_combination";
    case ParseErrorCode::axis_mismatch: return "axis_mismatch";
    case ParseErrorCode::tracking_needs_force: return "tracking_needs_force";
    case ParseErrorCode::too_many_subtasks: return "too_many_subtasks";
    case ParseErrorCode::too_many_tasks: return "too_many_tasks";
    case ParseErrorCode::too_many_comparisons: return "too_many_comparisons";
    case ParseErrorCode::bad_nesting: return "bad_nesting";
    case ParseErrorCode::unexpected_end: return "unexpected_end";
  }
  return "unknown";
}

void reset(Program& p) {
  p.subtask_count = 0;
  p.task_count = 0;
  // Copies of constant defaults (a temporary SubtaskSpec{} per element would be a large
  // stack object; GCC 12 also fails on it).
  static constexpr SubtaskSpec kEmptySubtask{};
  static constexpr TaskBlock kEmptyBlock{};
  for (SubtaskSpec& s : p.subtasks) s = kEmptySubtask;
  for (TaskBlock& b : p.tasks) b = kEmptyBlock;
}

namespace {

struct Cursor {
  std::size_t at = 0;
  std::uint32_t line = 1;
  std::uint32_t column = 1;
  SourcePos pos() const { return SourcePos{line, column}; }
};

enum class Tok : std::uint8_t { end, word, number, symbol, bad };
enum class Sym : std::uint8_t { none, colon, lbrace, rbrace, dash, lt, gt, le, ge };

struct Token {
  Tok kind = Tok::end;
  Sym sym = Sym::none;
  std::size_t begin = 0;
  std::size_t size = 0;
  SourcePos pos;
  Cursor after;
  DecimalParse number;
};

struct Unit {
  const char* text;
  int shift;  // decimal exponent applied to the value (ms -> s: -3)
};

// Unit tables. The first entry is the canonical spelling (printed form); all are accepted.
constexpr Unit kAxialVelocity[] = {{"mm/s", 0}, {"mm/sec", 0}};
constexpr Unit kPolarVelocity[] = {{"rad/s", 0}, {"rad/sec", 0}};
constexpr Unit kAxialForce[] = {{"N", 0}};
constexpr Unit kPolarForce[] = {{"Nmm", 0}, {"N·mm", 0}};
constexpr Unit kDistance[] = {{"mm", 0}};
constexpr Unit kAngle[] = {{"rad", 0}};
constexpr Unit kGain[] = {{"/s", 0}, {"1/s", 0}};
constexpr Unit kAxialCompliance[] = {{"mm/N", 0}};
constexpr Unit kPolarCompliance[] = {
    {"rad/Nmm", 0}, {"rad/N·mm", 0}, {"1/Nmm", 0}, {"1/N·mm", 0}};
constexpr Unit kTime[] = {{"s", 0}, {"sec", 0}, {"ms", -3}};

struct UnitSet {
  const Unit* units;
  int count;
  const char* what;  // "velocity in x", for messages
};

template <int N>
constexpr UnitSet units_of(const Unit (&u)[N], const char* what) {
  return UnitSet{u, N, what};
}

bool is_alpha(unsigned char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_alnum(unsigned char c) { return is_alpha(c) || is_digit(c); }
char lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

std::size_t cstr_len(const char* s) {
  std::size_t n = 0;
  while (s[n]) ++n;
  return n;
}

constexpr int kMaxQuoted = 24;  // bytes of a token quoted in a message

class Parser {
 public:
  Parser(const char* text, std::size_t size, Program& program, ParseError& err)
      : text_(text), size_(size), prog_(program), err_(err), msg_(nullptr, 0) {}

  bool run();

 private:
  // ---- characters and tokens ----
  unsigned char byte(std::size_t i) const {
    return i < size_ ? static_cast<unsigned char>(text_[i]) : 0;
  }
  bool at_end(const Cursor& c) const { return c.at >= size_; }
  void step(Cursor& c, std::size_t n) const;
  void skip_space(Cursor& c) const;
  Token lex(Cursor c) const;
  Token peek() const { return lex(cur_); }
  Token peek_after(const Token& t) const { return lex(t.after); }
  Token next() {
    Token t = lex(cur_);
    cur_ = t.after;
    return t;
  }
  Token lex_unit();

  bool word_equals(const Token& t, const char* kw, bool fold_case) const;
  bool is_word(const Token& t, const char* kw) const { return word_equals(t, kw, false); }
  bool is_word_nocase(const Token& t, const char* kw) const { return word_equals(t, kw, true); }
  bool is_sym(const Token& t, Sym s) const { return t.kind == Tok::symbol && t.sym == s; }
  bool axis_of(const Token& t, Axis& a) const;
  bool comparator_of(const Token& t, Comparator& c) const;

  // ---- errors ----
  TextSink& fail(SourcePos pos, ParseErrorCode code);
  TextSink& fail_at(const Token& t, ParseErrorCode code) { return fail(t.pos, code); }
  void describe(TextSink& m, const Token& t) const;
  void quote(TextSink& m, std::size_t begin, std::size_t size) const;
  /// Reports "expected <what>, found <t>" at t (code expected_token, or unexpected_end at the
  /// end of the input); returns false.
  bool expected(const Token& t, const char* what);
  /// "expected '<quoted>' <what>, found <t>" (either part may be null); returns false.
  bool report_expected(const Token& t, ParseErrorCode code, const char* quoted, const char* what);
  bool expect_word(const char* kw, const char* context);
  bool expect_sym(Sym s, const char* spelled, const char* context);
  /// Reports a keyword in the wrong case; returns true if it was one of `kws`.
  bool wrong_case(const Token& t, const char* const* kws, int n);

  // ---- grammar ----
  void parse_top_block();
  bool read_title(Title& title);
  void parse_subtask_block(BlockKind kind, const Title& title, SourcePos header,
                           std::uint8_t task_index);
  void parse_body(SubtaskSpec& s, SourcePos open);
  void parse_relation(SubtaskSpec& s);
  void parse_skill(SubtaskSpec& s);
  void parse_direction(SubtaskSpec& s);
  enum class Term : std::uint8_t { velocity, force, vision, tracking };
  bool parse_term(Axis a, DirectionSpec& d, Term& term);
  bool parse_quantity(const UnitSet& units, double& value, const char* after_what);
  /// After "feature": ("distance" | "angle") and an optional "in camera frame"; checks that
  /// the kind fits the axis.
  bool parse_feature(Axis a, VisionFeature& feature, bool& in_camera_frame);
  bool parse_positive(const UnitSet& units, double& value, const char* what);
  void parse_condition(Condition& c, const char* clause);
  bool parse_subject(Comparison& cmp);
  void parse_timeout(SubtaskSpec& s);
  void check_subtask(SubtaskSpec& s, SourcePos close);

  const char* text_;
  std::size_t size_;
  Program& prog_;
  ParseError& err_;
  TextSink msg_;
  Cursor cur_;
  bool failed_ = false;

  // Per subtask (reset by parse_body).
  SourcePos dir_pos_[kAxisCount] = {};
  bool dir_seen_[kAxisCount] = {};
  bool seen_relation_ = false, seen_skill_ = false, seen_until_ = false, seen_abort_ = false,
       seen_timeout_ = false;
};

void Parser::step(Cursor& c, std::size_t n) const {
  for (std::size_t i = 0; i < n && c.at < size_; ++i) {
    const unsigned char b = byte(c.at);
    ++c.at;
    if (b == '\n') {
      ++c.line;
      c.column = 1;
    } else if ((b & 0xC0) != 0x80) {
      ++c.column;  // one column per code point (continuation bytes do not count)
    }
  }
}

void Parser::skip_space(Cursor& c) const {
  while (!at_end(c)) {
    const unsigned char b = byte(c.at);
    if (b == ' ' || b == '\t' || b == '\r' || b == '\n') {
      step(c, 1);
    } else if (b == '#' || (b == '/' && byte(c.at + 1) == '/')) {
      while (!at_end(c) && byte(c.at) != '\n') step(c, 1);
    } else {
      break;
    }
  }
}

Token Parser::lex(Cursor c) const {
  skip_space(c);
  Token t;
  t.begin = c.at;
  t.pos = c.pos();
  if (at_end(c)) {
    t.kind = Tok::end;
    t.after = c;
    return t;
  }
  const unsigned char b = byte(c.at);
  const unsigned char b1 = byte(c.at + 1);
  const unsigned char b2 = byte(c.at + 2);
  std::size_t n = 0;
  if (is_alpha(b) || (b == 0xCE && b1 == 0xB8)) {  // word, possibly starting with θ (U+03B8)
    t.kind = Tok::word;
    n = is_alpha(b) ? 1 : 2;
    while (c.at + n < size_ && is_alnum(byte(c.at + n))) ++n;
  } else if (is_digit(b) || ((b == '+' || b == '-') && (is_digit(b1) || (b1 == '.' && is_digit(b2)))) ||
             (b == '.' && is_digit(b1))) {
    t.kind = Tok::number;
    t.number = parse_decimal(text_ + c.at, size_ - c.at);
    n = t.number.length > 0 ? t.number.length : 1;
  } else if (b == ':' || b == '{' || b == '}' || b == '-') {
    t.kind = Tok::symbol;
    t.sym = b == ':' ? Sym::colon : b == '{' ? Sym::lbrace : b == '}' ? Sym::rbrace : Sym::dash;
    n = 1;
  } else if (b == '<' || b == '>') {
    t.kind = Tok::symbol;
    const bool eq = b1 == '=';
    t.sym = b == '<' ? (eq ? Sym::le : Sym::lt) : (eq ? Sym::ge : Sym::gt);
    n = eq ? 2 : 1;
  } else if (b == 0xE2 && b1 == 0x89 && (b2 == 0xA4 || b2 == 0xA5)) {  // ≤ ≥
    t.kind = Tok::symbol;
    t.sym = b2 == 0xA4 ? Sym::le : Sym::ge;
    n = 3;
  } else if (b == 0xE2 && b1 == 0x80 && b2 == 0x93) {  // en dash, as in "variable – visual"
    t.kind = Tok::symbol;
    t.sym = Sym::dash;
    n = 3;
  } else {
    t.kind = Tok::bad;
    n = 1;
  }
  t.size = n;
  step(c, n);
  t.after = c;
  return t;
}

Token Parser::lex_unit() {
  Cursor c = cur_;
  while (!at_end(c) && (byte(c.at) == ' ' || byte(c.at) == '\t')) step(c, 1);
  Token t;
  t.kind = Tok::word;
  t.begin = c.at;
  t.pos = c.pos();
  std::size_t n = 0;
  while (c.at + n < size_) {
    const unsigned char b = byte(c.at + n);
    if (is_alnum(b) || b == '/') {
      ++n;
    } else if (b == 0xC2 && byte(c.at + n + 1) == 0xB7) {  // middle dot in N·mm
      n += 2;
    } else {
      break;
    }
  }
  t.size = n;
  if (n == 0) {
    t.kind = Tok::end;
    return t;
  }
  step(c, n);
  t.after = c;
  cur_ = c;
  return t;
}

bool Parser::word_equals(const Token& t, const char* kw, bool fold_case) const {
  if (t.kind != Tok::word) return false;
  const std::size_t n = cstr_len(kw);
  if (n != t.size) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = text_[t.begin + i];
    if (fold_case ? lower(c) != lower(kw[i]) : c != kw[i]) return false;
  }
  return true;
}

bool Parser::axis_of(const Token& t, Axis& a) const {
  struct Name {
    const char* text;
    Axis axis;
  };
  static constexpr Name kNames[] = {
      {"x", Axis::x},         {"y", Axis::y},         {"z", Axis::z},
      {"θx", Axis::thx},      {"θy", Axis::thy},      {"θz", Axis::thz},
      {"thx", Axis::thx},     {"thy", Axis::thy},     {"thz", Axis::thz},
      {"theta_x", Axis::thx}, {"theta_y", Axis::thy}, {"theta_z", Axis::thz},
  };
  for (const Name& n : kNames) {
    if (is_word(t, n.text)) {
      a = n.axis;
      return true;
    }
  }
  return false;
}

bool Parser::comparator_of(const Token& t, Comparator& c) const {
  if (t.kind != Tok::symbol) return false;
  switch (t.sym) {
    case Sym::gt: c = Comparator::greater; return true;
    case Sym::lt: c = Comparator::less; return true;
    case Sym::ge: c = Comparator::greater_equal; return true;
    case Sym::le: c = Comparator::less_equal; return true;
    default: return false;
  }
}

TextSink& Parser::fail(SourcePos pos, ParseErrorCode code) {
  if (failed_) {
    msg_ = TextSink(nullptr, 0);  // keep the first error only
    return msg_;
  }
  failed_ = true;
  err_.code = code;
  err_.pos = pos;
  msg_ = TextSink(err_.message, kMaxErrorMessage);
  return msg_;
}

void Parser::quote(TextSink& m, std::size_t begin, std::size_t size) const {
  std::size_t n = size;
  if (n > kMaxQuoted) {
    n = kMaxQuoted;
    while (n > 0 && (byte(begin + n) & 0xC0) == 0x80) --n;  // do not cut a UTF-8 sequence
  }
  m.put('\'');
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char b = byte(begin + i);
    m.put(b < 0x20 || b == 0x7F ? '?' : static_cast<char>(b));
  }
  if (n < size) m.put("...");
  m.put('\'');
}

void Parser::describe(TextSink& m, const Token& t) const {
  switch (t.kind) {
    case Tok::end: m.put("end of file"); return;
    case Tok::bad: {
      const unsigned char b = byte(t.begin);
      if (b >= 0x20 && b < 0x7F) {
        m.put("character ");
        quote(m, t.begin, 1);
      } else {
        constexpr char kHex[] = "0123456789ABCDEF";
        m.put("byte 0x");
        m.put(kHex[b >> 4]);
        m.put(kHex[b & 15]);
      }
      return;
    }
    default: quote(m, t.begin, t.size); return;
  }
}

bool Parser::report_expected(const Token& t, ParseErrorCode code, const char* quoted,
                             const char* what) {
  TextSink& m = fail_at(t, code);
  m.put("expected ");
  if (quoted) {
    m.put('\'');
    m.put(quoted);
    m.put('\'');
    if (what) m.put(' ');
  }
  if (what) m.put(what);
  m.put(", found ");
  describe(m, t);
  return false;
}

bool Parser::expected(const Token& t, const char* what) {
  return report_expected(
      t, t.kind == Tok::end ? ParseErrorCode::unexpected_end : ParseErrorCode::expected_token,
      nullptr, what);
}

bool Parser::expect_word(const char* kw, const char* context) {
  const Token t = peek();
  if (is_word(t, kw)) {
    next();
    return true;
  }
  return report_expected(t,
                         is_word_nocase(t, kw) ? ParseErrorCode::wrong_keyword_case
                                               : ParseErrorCode::expected_token,
                         kw, context);
}

bool Parser::expect_sym(Sym s, const char* spelled, const char* context) {
  const Token t = peek();
  if (is_sym(t, s)) {
    next();
    return true;
  }
  return report_expected(
      t, t.kind == Tok::end ? ParseErrorCode::unexpected_end : ParseErrorCode::expected_token,
      spelled, context);
}

bool Parser::wrong_case(const Token& t, const char* const* kws, int n) {
  for (int i = 0; i < n; ++i) {
    if (is_word_nocase(t, kws[i]) && !is_word(t, kws[i])) {
      TextSink& m = fail_at(t, ParseErrorCode::wrong_keyword_case);
      m.put("keyword ");
      describe(m, t);
      m.put(" must be written '");
      m.put(kws[i]);
      m.put("'");
      return true;
    }
  }
  return false;
}

bool Parser::run() {
  reset(prog_);
  err_ = ParseError{};
  if (size_ > kMaxSourceBytes) {
    TextSink& m = fail(SourcePos{1, 1}, ParseErrorCode::input_too_large);
    m.put("input larger than ");
    m.put_int(static_cast<std::int64_t>(kMaxSourceBytes));
    m.put(" bytes");
    return false;
  }
  if (peek().kind == Tok::end) {
    TextSink& m = fail_at(peek(), ParseErrorCode::expected_block);
    m.put("expected TASK or SUBTASK, found end of file (empty program)");
  }
  while (!failed_ && peek().kind != Tok::end) parse_top_block();
  if (failed_) {
    reset(prog_);
    return false;
  }
  return true;
}

bool Parser::read_title(Title& title) {
  Cursor c = cur_;
  while (!at_end(c) && (byte(c.at) == ' ' || byte(c.at) == '\t')) step(c, 1);
  const Cursor start = c;
  std::size_t last = c.at;  // end of the title without trailing blanks
  while (!at_end(c)) {
    const unsigned char b = byte(c.at);
    if (b == '{' || b == '\n' || b == '\r' || b == '#' || (b == '/' && byte(c.at + 1) == '/')) break;
    if ((b < 0x20 && b != '\t') || b == 0x7F) {
      TextSink& m = fail(c.pos(), ParseErrorCode::bad_title);
      m.put("control character in a title");
      return false;
    }
    std::size_t n = 1;
    if (b >= 0x80) {  // a well-formed UTF-8 sequence
      n = (b & 0xE0) == 0xC0 ? 2 : (b & 0xF0) == 0xE0 ? 3 : (b & 0xF8) == 0xF0 ? 4 : 0;
      bool good = n >= 2 && b >= 0xC2 && b <= 0xF4;
      for (std::size_t i = 1; good && i < n; ++i) good = (byte(c.at + i) & 0xC0) == 0x80;
      if (!good || c.at + n > size_) {
        TextSink& m = fail(c.pos(), ParseErrorCode::bad_title);
        m.put("malformed UTF-8 in a title");
        return false;
      }
    }
    step(c, n);
    if (b != ' ' && b != '\t') last = c.at;
  }
  // Trailing colons (and the blanks around them) are not part of the title: "1.3:" is "1.3".
  std::size_t end = last;
  while (end > start.at && byte(end - 1) == ':') {
    --end;
    while (end > start.at && (byte(end - 1) == ' ' || byte(end - 1) == '\t')) --end;
  }
  if (end == start.at) {
    TextSink& m = fail(start.pos(), ParseErrorCode::bad_title);
    m.put("expected a title after the block keyword (e.g. 'SUBTASK 1.3: {')");
    return false;
  }
  if (!title.assign(text_ + start.at, end - start.at)) {
    TextSink& m = fail(start.pos(), ParseErrorCode::bad_title);
    m.put("title longer than ");
    m.put_int(kMaxTitleBytes);
    m.put(" bytes");
    return false;
  }
  cur_ = c;
  return true;
}

void Parser::parse_top_block() {
  Token kw = next();
  BlockKind kind;
  if (is_word(kw, "TASK")) {
    kind = BlockKind::task;
  } else if (is_word(kw, "SUBTASK")) {
    kind = BlockKind::subtask;
  } else {
    static const char* const kBlocks[] = {"TASK", "SUBTASK"};
    if (wrong_case(kw, kBlocks, 2)) return;
    TextSink& m = fail_at(kw, ParseErrorCode::expected_block);
    m.put("expected TASK or SUBTASK, found ");
    describe(m, kw);
    return;
  }
  if (prog_.task_count >= kMaxTasks) {
    TextSink& m = fail_at(kw, ParseErrorCode::too_many_tasks);
    m.put("more than ");
    m.put_int(kMaxTasks);
    m.put(" top-level blocks in one file");
    return;
  }
  Title title;
  if (!read_title(title)) return;
  if (!expect_sym(Sym::lbrace, "{", "after the title")) return;

  const auto task_index = prog_.task_count++;
  TaskBlock& block = prog_.tasks[task_index];
  block.kind = kind;
  block.title = title;
  block.first = prog_.subtask_count;

  if (kind == BlockKind::task && is_word(peek(), "SUBTASK")) {
    block.grouped = true;
    while (!failed_) {
      Token t = peek();
      if (is_sym(t, Sym::rbrace)) break;
      if (is_word(t, "SUBTASK")) {
        Token sub = next();
        Title sub_title;
        if (!read_title(sub_title)) return;
        if (!expect_sym(Sym::lbrace, "{", "after the title")) return;
        parse_subtask_block(BlockKind::subtask, sub_title, sub.pos, task_index);
        continue;
      }
      if (is_word(t, "TASK")) {
        TextSink& m = fail_at(t, ParseErrorCode::bad_nesting);
        m.put("a TASK cannot contain another TASK (only SUBTASK blocks)");
        return;
      }
      if (t.kind != Tok::end) {
        TextSink& m = fail_at(t, ParseErrorCode::bad_nesting);
        m.put("expected SUBTASK or '}' in a TASK that holds SUBTASK blocks, found ");
        describe(m, t);
      } else {
        expected(t, "SUBTASK or '}'");
      }
      return;
    }
    if (failed_) return;
    next();  // '}'
  } else {
    parse_subtask_block(kind, title, kw.pos, task_index);
  }
  if (failed_) return;
  block.count = static_cast<std::uint8_t>(prog_.subtask_count - block.first);
}

void Parser::parse_subtask_block(BlockKind kind, const Title& title, SourcePos header,
                                 std::uint8_t task_index) {
  if (prog_.subtask_count >= kMaxSubtasks) {
    TextSink& m = fail(header, ParseErrorCode::too_many_subtasks);
    m.put("more than ");
    m.put_int(kMaxSubtasks);
    m.put(" subtasks in one program");
    return;
  }
  SubtaskSpec& s = prog_.subtasks[prog_.subtask_count++];
  s.kind = kind;
  s.title = title;
  s.task_index = task_index;
  s.pos = header;
  parse_body(s, header);
  if (failed_) return;
  for (int i = 0; i < kAxisCount; ++i) s.dir_pos[i] = dir_pos_[i];
  const Token close = next();  // parse_body stops at '}'
  check_subtask(s, close.pos);
}

void Parser::parse_body(SubtaskSpec& s, SourcePos open) {
  for (int i = 0; i < kAxisCount; ++i) {
    dir_seen_[i] = false;
    dir_pos_[i] = SourcePos{};
  }
  seen_relation_ = seen_skill_ = seen_until_ = seen_abort_ = seen_timeout_ = false;
  static const char* const kKeywords[] = {"with", "task", "skill", "until", "abort", "timeout"};
  while (!failed_) {
    Token t = peek();
    if (t.kind == Tok::end) {
      TextSink& m = fail_at(t, ParseErrorCode::unexpected_end);
      m.put("expected '}' to close the block opened at line ");
      m.put_int(open.line);
      m.put(", found end of file");
      return;
    }
    if (is_sym(t, Sym::rbrace)) break;
    Axis a;
    if (is_word(t, "with") || is_word(t, "task")) {
      parse_relation(s);
    } else if (is_word(t, "skill")) {
      parse_skill(s);
    } else if (is_word(t, "until")) {
      next();
      if (seen_until_) {
        TextSink& m = fail_at(t, ParseErrorCode::duplicate);
        m.put("a subtask has one 'until' clause (combine conditions with 'and'/'or')");
        return;
      }
      seen_until_ = true;
      parse_condition(s.until, "until");
    } else if (is_word(t, "abort")) {
      next();
      if (seen_abort_) {
        TextSink& m = fail_at(t, ParseErrorCode::duplicate);
        m.put("a subtask has one 'abort if' clause (combine conditions with 'or')");
        return;
      }
      seen_abort_ = true;
      if (!expect_word("if", "after 'abort'")) return;
      parse_condition(s.abort_if, "abort if");
    } else if (is_word(t, "timeout")) {
      parse_timeout(s);
    } else if (axis_of(t, a)) {
      parse_direction(s);
    } else if (is_word(t, "TASK") || is_word(t, "SUBTASK")) {
      TextSink& m = fail_at(t, ParseErrorCode::bad_nesting);
      m.put("blocks cannot be nested here: only a TASK without directions may hold SUBTASK "
            "blocks");
      return;
    } else {
      if (wrong_case(t, kKeywords, 6)) return;
      TextSink& m = fail_at(t, ParseErrorCode::unknown_keyword);
      m.put("expected a direction (x, y, z, θx, θy, θz), 'task frame:', 'until', 'abort if', "
            "'timeout' or '}', found ");
      describe(m, t);
      return;
    }
  }
  if (failed_) return;
  if (!seen_relation_) {
    TextSink& m = fail_at(peek(), ParseErrorCode::missing_relation);
    m.put("missing 'task frame:' line (fixed, variable or variable - visual servoing)");
  }
}

void Parser::parse_relation(SubtaskSpec& s) {
  Token first = next();
  if (is_word(first, "with")) {
    if (!expect_word("task", "after 'with' (as in 'with task frame: fixed')")) return;
  }
  if (!expect_word("frame", "after 'task'")) return;
  if (!expect_sym(Sym::colon, ":", "after 'task frame'")) return;
  Token r = next();
  TaskFrameRelation rel;
  if (is_word(r, "fixed")) {
    rel = TaskFrameRelation::fixed;
  } else if (is_word(r, "variable")) {
    rel = TaskFrameRelation::variable;
    if (is_sym(peek(), Sym::dash)) {
      next();
      if (!expect_word("visual", "after 'variable -'")) return;
      if (!expect_word("servoing", "after 'variable - visual'")) return;
      rel = TaskFrameRelation::variable_visual_servoing;
    }
  } else {
    static const char* const kRel[] = {"fixed", "variable"};
    if (wrong_case(r, kRel, 2)) return;
    expected(r, "'fixed', 'variable' or 'variable - visual servoing' after 'task frame:'");
    return;
  }
  if (seen_relation_) {
    TextSink& m = fail_at(first, ParseErrorCode::duplicate);
    m.put("'task frame:' given twice in one subtask");
    return;
  }
  seen_relation_ = true;
  s.relation = rel;
}

void Parser::parse_skill(SubtaskSpec& s) {
  Token kw = next();
  if (!expect_sym(Sym::colon, ":", "after 'skill'")) return;
  Token name = next();
  if (name.kind != Tok::word) {
    expected(name, "a skill name (letters, digits, '_') after 'skill:'");
    return;
  }
  if (byte(name.begin) >= 0x80) {  // a word starting with θ
    TextSink& m = fail_at(name, ParseErrorCode::expected_token);
    m.put("a skill name is ASCII (letters, digits, '_')");
    return;
  }
  if (seen_skill_) {
    TextSink& m = fail_at(kw, ParseErrorCode::duplicate);
    m.put("'skill:' given twice in one subtask");
    return;
  }
  if (!s.skill.assign(text_ + name.begin, name.size)) {
    TextSink& m = fail_at(name, ParseErrorCode::expected_token);
    m.put("skill name longer than ");
    m.put_int(kMaxSkillBytes);
    m.put(" bytes");
    return;
  }
  seen_skill_ = true;
}

bool Parser::parse_quantity(const UnitSet& units, double& value, const char* after_what) {
  Token num = next();
  if (num.kind != Tok::number) {
    TextSink& m = fail_at(num, ParseErrorCode::expected_number);
    m.put("expected a number");
    if (after_what) {
      m.put(" after ");
      m.put(after_what);
    }
    m.put(", found ");
    describe(m, num);
    return false;
  }
  if (num.number.error != DecimalError::ok) {
    TextSink& m = fail_at(num, ParseErrorCode::bad_number);
    describe(m, num);
    m.put(num.number.error == DecimalError::too_many_digits
              ? " has more than 15 significant digits"
              : " is not a valid number");
    return false;
  }
  Token unit = lex_unit();
  if (unit.kind == Tok::end) {
    TextSink& m = fail(unit.pos, ParseErrorCode::expected_unit);
    m.put("expected a unit for ");
    m.put(units.what);
    m.put(" (");
    m.put(units.units[0].text);
    m.put(") after ");
    describe(m, num);
    return false;
  }
  for (int i = 0; i < units.count; ++i) {
    const Unit& u = units.units[i];
    if (unit.size == cstr_len(u.text) && is_word(unit, u.text)) {
      const DecimalError e = num.number.to_double(value, u.shift);
      if (e != DecimalError::ok) {
        TextSink& m = fail_at(num, ParseErrorCode::bad_number);
        describe(m, num);
        m.put(" is out of range (0 or a magnitude between 1e-8 and 1e15)");
        return false;
      }
      return true;
    }
  }
  TextSink& m = fail_at(unit, ParseErrorCode::wrong_unit);
  m.put("wrong unit ");
  describe(m, unit);
  m.put(" for ");
  m.put(units.what);
  m.put(": expected ");
  for (int i = 0; i < units.count; ++i) {
    if (i > 0) m.put(i + 1 == units.count ? " or " : ", ");
    m.put(units.units[i].text);
  }
  return false;
}

bool Parser::parse_positive(const UnitSet& units, double& value, const char* what) {
  const Token num = peek();
  if (!parse_quantity(units, value, what)) return false;
  if (!(value > 0.0)) {
    TextSink& m = fail_at(num, ParseErrorCode::value_not_positive);
    m.put(what);
    m.put(" must be greater than 0, found ");
    describe(m, num);
    return false;
  }
  return true;
}

bool Parser::parse_feature(Axis a, VisionFeature& feature, bool& in_camera_frame) {
  const Token kind = next();
  if (is_word(kind, "distance")) {
    feature = VisionFeature::distance;
  } else if (is_word(kind, "angle")) {
    feature = VisionFeature::angle;
  } else {
    return expected(kind, "'distance' or 'angle' after 'feature'");
  }
  const bool angle = feature == VisionFeature::angle;
  if (angle != is_polar(a)) {
    TextSink& m = fail_at(kind, ParseErrorCode::axis_mismatch);
    m.put(angle ? "'feature angle' needs a polar direction (θx, θy, θz), not "
                : "'feature distance' needs an axial direction (x, y, z), not ");
    m.put(to_string(a));
    return false;
  }
  if (is_word(peek(), "in")) {
    next();
    if (!expect_word("camera", "after 'in'")) return false;
    if (!expect_word("frame", "after 'in camera'")) return false;
    in_camera_frame = true;
  }
  return true;
}

bool Parser::parse_term(Axis a, DirectionSpec& d, Term& term) {
  const bool polar = is_polar(a);
  Token k = next();
  if (is_word(k, "velocity")) {
    term = Term::velocity;
    return parse_quantity(polar ? units_of(kPolarVelocity, "a polar velocity")
                                : units_of(kAxialVelocity, "an axial velocity"),
                          d.velocity, "'velocity'");
  }
  if (is_word(k, "force")) {
    term = Term::force;
    d.force.gain = kDefaultForceGain;
    d.force.compliance = default_compliance(a);
    return parse_quantity(polar ? units_of(kPolarForce, "a moment (polar force)")
                                : units_of(kAxialForce, "an axial force"),
                          d.force.setpoint, "'force'");
  }
  if (is_word(k, "feature")) {
    term = Term::vision;
    if (!parse_feature(a, d.vision.feature, d.vision.in_camera_frame)) return false;
    const bool angle = d.vision.feature == VisionFeature::angle;
    d.vision.gain = kDefaultVisionGain;
    return parse_quantity(angle ? units_of(kAngle, "a feature angle")
                                : units_of(kDistance, "a feature distance"),
                          d.vision.setpoint, angle ? "'feature angle'" : "'feature distance'");
  }
  if (is_word(k, "track")) {
    term = Term::tracking;
    if (!expect_word("on", "after 'track'")) return false;
    Token src = next();
    if (is_word(src, "velocities")) {
      d.tracking.source = TrackingSource::velocities;
    } else if (is_word(src, "forces")) {
      d.tracking.source = TrackingSource::forces;
    } else if (is_word(src, "moment")) {
      d.tracking.source = TrackingSource::moment;
    } else {
      return expected(src, "'velocities', 'forces' or 'moment' after 'track on'");
    }
    const bool needs_polar = d.tracking.source != TrackingSource::moment;
    if (needs_polar != polar) {
      TextSink& m = fail_at(src, ParseErrorCode::axis_mismatch);
      m.put(needs_polar ? "tracking on velocities or forces identifies an angle (3.11)/(3.12): "
                          "it needs a polar direction, not "
                        : "tracking on moment identifies a distance (4.6): it needs an axial "
                          "direction, not ");
      m.put(to_string(a));
      return false;
    }
    d.tracking.gain = kDefaultTrackingGain;
    return true;
  }
  static const char* const kTerms[] = {"velocity", "force", "feature", "track"};
  if (wrong_case(k, kTerms, 4)) return false;
  TextSink& m = fail_at(k, ParseErrorCode::expected_token);
  m.put("expected 'velocity', 'force', 'feature' or 'track' after '");
  m.put(to_string(a));
  m.put(":', found ");
  describe(m, k);
  return false;
}

void Parser::parse_direction(SubtaskSpec& s) {
  const Token axis_tok = next();
  Axis a = Axis::x;
  axis_of(axis_tok, a);
  const int ai = index(a);
  if (dir_seen_[ai]) {
    TextSink& m = fail_at(axis_tok, ParseErrorCode::duplicate);
    m.put("direction ");
    m.put(to_string(a));
    m.put(" given twice (first at line ");
    m.put_int(dir_pos_[ai].line);
    m.put(")");
    return;
  }
  dir_seen_[ai] = true;
  dir_pos_[ai] = axis_tok.pos;
  if (is_sym(peek(), Sym::colon)) next();

  DirectionSpec d;
  Term term = Term::velocity;
  if (!parse_term(a, d, term)) return;
  bool has[4] = {};
  has[static_cast<int>(term)] = true;
  bool gain_set = false, compliance_set = false, min_set = false, second = false;
  while (!failed_) {
    Token m = peek();
    if (is_word(m, "gain")) {
      next();
      if (term == Term::velocity) {
        TextSink& e = fail_at(m, ParseErrorCode::invalid_combination);
        e.put("a velocity term takes no gain (the set-point is commanded as is)");
        return;
      }
      if (gain_set) {
        TextSink& e = fail_at(m, ParseErrorCode::duplicate);
        e.put("gain given twice for the same term");
        return;
      }
      double g = 0.0;
      if (!parse_positive(units_of(kGain, "a gain"), g, "the gain")) return;
      gain_set = true;
      (term == Term::force ? d.force.gain : term == Term::vision ? d.vision.gain : d.tracking.gain) =
          g;
    } else if (is_word(m, "compliance")) {
      next();
      if (term != Term::force) {
        TextSink& e = fail_at(m, ParseErrorCode::invalid_combination);
        e.put("'compliance' belongs to a force term");
        return;
      }
      if (compliance_set) {
        TextSink& e = fail_at(m, ParseErrorCode::duplicate);
        e.put("compliance given twice");
        return;
      }
      if (!parse_positive(is_polar(a) ? units_of(kPolarCompliance, "a polar compliance")
                                      : units_of(kAxialCompliance, "an axial compliance"),
                          d.force.compliance, "the compliance")) {
        return;
      }
      compliance_set = true;
    } else if (is_word(m, "min")) {
      next();
      Token what = next();
      const bool speed = is_word(what, "speed");
      if (!speed && !is_word(what, "force")) {
        expected(what, "'speed' or 'force' after 'min'");
        return;
      }
      const bool wants_speed = d.tracking.source == TrackingSource::velocities;
      if (term != Term::tracking || speed != wants_speed) {
        TextSink& e = fail_at(m, ParseErrorCode::invalid_combination);
        e.put(speed ? "'min speed' belongs to 'track on velocities'"
                    : "'min force' belongs to 'track on forces' or 'track on moment'");
        return;
      }
      if (min_set) {
        TextSink& e = fail_at(m, ParseErrorCode::duplicate);
        e.put("minimum given twice");
        return;
      }
      if (speed) {
        if (!parse_positive(units_of(kAxialVelocity, "a tangential speed"), d.tracking.min_speed,
                            "the tracking minimum speed")) {
          return;
        }
      } else if (!parse_positive(units_of(kAxialForce, "a normal force"), d.tracking.min_force,
                                 "the tracking minimum force")) {
        return;
      }
      min_set = true;
    } else if (is_word(m, "with") && is_word(peek_after(m), "feedforward")) {
      next();
      next();
      if (d.feedforward) {
        TextSink& e = fail_at(m, ParseErrorCode::duplicate);
        e.put("'with feedforward' given twice");
        return;
      }
      d.feedforward = true;
    } else if (is_word(m, "adaptive")) {
      next();
      if (term != Term::velocity || is_polar(a)) {
        TextSink& e = fail_at(m, ParseErrorCode::invalid_combination);
        e.put("'adaptive' belongs to an axial velocity term (the cruise speed along a contour)");
        return;
      }
      if (d.adaptive) {
        TextSink& e = fail_at(m, ParseErrorCode::duplicate);
        e.put("'adaptive' given twice");
        return;
      }
      d.adaptive = true;
    } else if (is_word(m, "and")) {
      next();
      if (second) {
        TextSink& e = fail_at(m, ParseErrorCode::invalid_combination);
        e.put("at most two terms share a direction (force and feature, a1/p1)");
        return;
      }
      second = true;
      const Token t2 = peek();
      Term term2 = Term::velocity;
      if (!parse_term(a, d, term2)) return;
      const bool pair_ok = (term == Term::force && term2 == Term::vision) ||
                           (term == Term::vision && term2 == Term::force);
      if (!pair_ok) {
        TextSink& e = fail_at(t2, ParseErrorCode::invalid_combination);
        e.put("only a force and a feature term can share a direction (a1/p1); use "
              "'with feedforward' for the other shared forms");
        return;
      }
      has[static_cast<int>(term2)] = true;
      term = term2;
      gain_set = compliance_set = min_set = false;
    } else {
      break;
    }
  }
  if (failed_) return;
  if (has[static_cast<int>(Term::force)]) {
    d.type = ControlType::force;
    d.shared_vision = has[static_cast<int>(Term::vision)];
  } else if (has[static_cast<int>(Term::vision)]) {
    d.type = ControlType::vision;
  } else if (has[static_cast<int>(Term::tracking)]) {
    d.type = ControlType::tracking;
  } else {
    d.type = ControlType::velocity;
  }
  s.direction(a) = d;
}

bool Parser::parse_subject(Comparison& cmp) {
  Token t = next();
  cmp.pos = t.pos;
  Axis a;
  if (axis_of(t, a)) {
    cmp.axis = a;
    Token what = next();
    if (is_word(what, "force")) {
      cmp.subject = Subject::force;
      return true;
    }
    if (is_word(what, "feature")) {
      VisionFeature f = VisionFeature::distance;
      if (!parse_feature(a, f, cmp.in_camera_frame)) return false;
      cmp.subject = f == VisionFeature::angle ? Subject::feature_angle : Subject::feature_distance;
      return true;
    }
    TextSink& m = fail_at(what, ParseErrorCode::expected_token);
    m.put("expected 'force' or 'feature' after '");
    m.put(to_string(a));
    m.put("' in a condition, found ");
    describe(m, what);
    return false;
  }
  if (is_word(t, "relative")) {
    cmp.subject = Subject::relative_distance;
    return expect_word("distance", "after 'relative'");
  }
  if (is_word(t, "time")) {
    cmp.subject = Subject::elapsed_time;
    return true;
  }
  if (is_word(t, "elapsed")) {
    cmp.subject = Subject::elapsed_time;
    return expect_word("time", "after 'elapsed'");
  }
  static const char* const kSubjects[] = {"relative", "time", "elapsed"};
  if (wrong_case(t, kSubjects, 3)) return false;
  return expected(t, "a condition (e.g. 'y force > 15 N', 'θz feature angle < 0.1 rad', "
                     "'relative distance > 250 mm', 'time > 5 s')");
}

void Parser::parse_condition(Condition& c, const char* clause) {
  Comparison prev;
  bool have_prev = false;
  Connective connective = Connective::first;
  while (!failed_) {
    Comparison cmp;
    cmp.connective = connective;
    Token t = peek();
    Comparator op;
    if (have_prev && comparator_of(t, op)) {
      // Implied subject: "θz feature angle > -0.1 rad and < 0.1 rad".
      cmp.subject = prev.subject;
      cmp.axis = prev.axis;
      cmp.in_camera_frame = prev.in_camera_frame;
      cmp.pos = t.pos;
    } else if (!parse_subject(cmp)) {
      return;
    }
    Token opt = next();
    if (!comparator_of(opt, op)) {
      TextSink& m = fail_at(opt, ParseErrorCode::expected_token);
      m.put("expected a comparison ('<', '>', '<=', '>=') in the '");
      m.put(clause);
      m.put("' clause, found ");
      describe(m, opt);
      return;
    }
    cmp.op = op;
    UnitSet units = units_of(kTime, "a time");
    switch (cmp.subject) {
      case Subject::force:
        units = is_polar(cmp.axis) ? units_of(kPolarForce, "a moment condition")
                                   : units_of(kAxialForce, "a force condition");
        break;
      case Subject::feature_distance: units = units_of(kDistance, "a feature distance"); break;
      case Subject::feature_angle: units = units_of(kAngle, "a feature angle"); break;
      case Subject::relative_distance: units = units_of(kDistance, "a relative distance"); break;
      case Subject::elapsed_time: break;
    }
    if (!parse_quantity(units, cmp.value, "the comparison")) return;
    if (c.count >= kMaxComparisons) {
      TextSink& m = fail(cmp.pos, ParseErrorCode::too_many_comparisons);
      m.put("more than ");
      m.put_int(kMaxComparisons);
      m.put(" comparisons in one '");
      m.put(clause);
      m.put("' clause");
      return;
    }
    c.items[c.count++] = cmp;
    prev = cmp;
    have_prev = true;
    Token n = peek();
    if (is_word(n, "and")) {
      connective = Connective::and_;
    } else if (is_word(n, "or")) {
      connective = Connective::or_;
    } else {
      static const char* const kConn[] = {"and", "or"};
      if (wrong_case(n, kConn, 2)) return;
      break;
    }
    next();
  }
}

void Parser::parse_timeout(SubtaskSpec& s) {
  Token kw = next();
  if (seen_timeout_) {
    TextSink& m = fail_at(kw, ParseErrorCode::duplicate);
    m.put("'timeout' given twice in one subtask");
    return;
  }
  seen_timeout_ = true;
  parse_positive(units_of(kTime, "a timeout"), s.timeout_s, "the timeout");
}

void Parser::check_subtask(SubtaskSpec& s, SourcePos close) {
  const SpecCheck r = validate(s);
  if (r.ok()) return;
  const SourcePos pos = r.comparison >= 0
                            ? (r.in_abort ? s.abort_if : s.until).items[r.comparison].pos
                            : (dir_pos_[index(r.axis)].line ? dir_pos_[index(r.axis)] : close);
  if (r.error == SpecError::tracking_needs_force ||
      r.error == SpecError::tracking_ambiguous_force) {
    const Axis k = axial_of(r.axis);
    const Axis c1 = axis_from_index((index(k) + 1) % 3);
    const Axis c2 = axis_from_index((index(k) + 2) % 3);
    TextSink& m = fail(pos, ParseErrorCode::tracking_needs_force);
    m.put("tracking in ");
    m.put(to_string(r.axis));
    m.put(" needs exactly one force direction among ");
    m.put(to_string(c1));
    m.put(" and ");
    m.put(to_string(c2));
    m.put(r.error == SpecError::tracking_needs_force ? " (found none)" : " (found both)");
    return;
  }
  TextSink& m = fail(pos, ParseErrorCode::invalid_combination);
  m.put("invalid specification of ");
  m.put(to_string(r.axis));
  m.put(": ");
  m.put(to_string(r.error));
}

}  // namespace

static_assert(sizeof(Parser) <= kParserStateBytes, "parser state exceeds its documented bound");

bool parse_program(const char* text, std::size_t size, Program& out, ParseError& err) {
  if (!text) size = 0;
  Parser p(text ? text : "", size, out, err);
  return p.run();
}

}  // namespace visforce::tff
