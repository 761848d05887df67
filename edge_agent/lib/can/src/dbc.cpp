#include "cooptraj/can/dbc.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "cooptraj/can/frame.hpp"
#include "cooptraj/common/text.hpp"

namespace cooptraj::can {

const DbcSignal* DbcMessage::find_signal(std::string_view signal_name) const noexcept {
  for (const DbcSignal& s : signals) {
    if (s.name == signal_name) return &s;
  }
  return nullptr;
}

const DbcSignal* DbcMessage::multiplexor() const noexcept {
  for (const DbcSignal& s : signals) {
    if (s.mux_role == MuxRole::kMultiplexor) return &s;
  }
  return nullptr;
}

namespace {
std::uint64_t id_key(std::uint32_t id, bool extended) noexcept {
  return (static_cast<std::uint64_t>(extended) << 32U) | id;
}
}  // namespace

const DbcMessage* DbcDatabase::find_message(std::uint32_t id, bool extended) const noexcept {
  const auto it = by_id_.find(id_key(id, extended));
  return it == by_id_.end() ? nullptr : &messages[it->second];
}

const DbcMessage* DbcDatabase::find_message(std::string_view message_name) const noexcept {
  const auto it = by_name_.find(std::string(message_name));
  return it == by_name_.end() ? nullptr : &messages[it->second];
}

std::size_t DbcDatabase::signal_count() const noexcept {
  std::size_t n = 0;
  for (const DbcMessage& m : messages) n += m.signals.size();
  return n;
}

void DbcDatabase::reindex() {
  by_id_.clear();
  by_name_.clear();
  for (std::size_t i = 0; i < messages.size(); ++i) {
    if (!messages[i].pseudo) by_id_.emplace(id_key(messages[i].id, messages[i].extended), i);
    by_name_.emplace(messages[i].name, i);
  }
}

namespace {

struct Token {
  enum class Kind : std::uint8_t { kWord, kString, kPunct } kind = Kind::kWord;
  std::string text;
};

bool is_blank(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
bool is_punct(char c) noexcept {
  return c == ':' || c == ';' || c == '|' || c == '@' || c == '(' || c == ')' || c == '[' || c == ']' || c == ',';
}

/// Whether `text` ends inside a "..." string (backslash escapes a quote).
bool ends_inside_string(std::string_view text, bool inside) noexcept {
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (inside && text[i] == '\\') {
      ++i;
    } else if (text[i] == '"') {
      inside = !inside;
    }
  }
  return inside;
}

void tokenize(std::string_view text, std::vector<Token>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (is_blank(c)) {
      ++i;
    } else if (c == '"') {
      Token t{Token::Kind::kString, {}};
      ++i;
      while (i < text.size() && text[i] != '"') {
        if (text[i] == '\\' && i + 1 < text.size()) ++i;
        t.text += text[i++];
      }
      ++i;  // closing quote (the caller joined lines until strings close)
      out.push_back(std::move(t));
    } else if (is_punct(c)) {
      out.push_back({Token::Kind::kPunct, std::string(1, c)});
      ++i;
    } else {
      const std::size_t start = i;
      while (i < text.size() && !is_blank(text[i]) && !is_punct(text[i]) && text[i] != '"') ++i;
      out.push_back({Token::Kind::kWord, std::string(text.substr(start, i - start))});
    }
  }
}

/// DBC keywords are upper case, digits and '_' (BA_DEF_, SIG_VALTYPE_, FILTER).
bool is_keyword(std::string_view word) noexcept {
  if (word.empty()) return false;
  for (const char c : word) {
    if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

bool parse_double(std::string_view text, double& out) noexcept {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size() && std::isfinite(out);
}

bool parse_uint(std::string_view text, std::uint64_t& out) noexcept {
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size();
}

bool parse_int(std::string_view text, std::int64_t& out) noexcept {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  if (ec == std::errc() && ptr == text.data() + text.size()) return true;
  std::uint64_t u = 0;  // value tables of 64-bit unsigned signals
  if (parse_uint(text, u)) {
    out = static_cast<std::int64_t>(u);
    return true;
  }
  double d = 0;  // some generators write "1.0"
  if (parse_double(text, d) && d == std::floor(d) && std::fabs(d) < 9.2e18) {
    out = static_cast<std::int64_t>(d);
    return true;
  }
  return false;
}

constexpr std::uint32_t kMaxPayloadBits = 8 * kMaxFdLen;

class Parser {
 public:
  Parser(std::istream& input, std::string_view source) : input_(input), source_(source) {
    db_.source = std::string(source);
  }

  DbcDatabase run() {
    std::string line;
    bool in_ns_block = false;
    while (std::getline(input_, line)) {
      ++line_no_;
      stmt_line_ = line_no_;
      if (line_no_ == 1) erase_utf8_bom(line);
      std::size_t first = 0;
      while (first < line.size() && is_blank(line[first])) ++first;
      if (first == line.size()) continue;
      const bool indented = first > 0;
      if (in_ns_block) {
        if (indented) continue;
        in_ns_block = false;
      }
      std::string text = line.substr(first);
      bool inside = ends_inside_string(text, false);
      while (inside) {
        std::string more;
        if (!std::getline(input_, more)) fail("unterminated string");
        ++line_no_;
        text += '\n';
        text += more;
        inside = ends_inside_string(more, inside);
      }
      tokenize(text, toks_);
      pos_ = 0;
      if (toks_.empty()) continue;
      const std::string keyword = toks_[0].kind == Token::Kind::kWord ? toks_[0].text : std::string();
      pos_ = 1;
      if (keyword == "SG_") {
        parse_signal();
        continue;
      }
      current_message_ = kNone;
      if (keyword == "BO_") {
        parse_message();
      } else if (keyword == "VERSION") {
        db_.version = expect_string("VERSION text");
      } else if (keyword == "NS_") {
        in_ns_block = true;
      } else if (keyword == "BU_") {
        expect_punct(':', "after BU_");
        while (const Token* t = peek()) {
          if (t->kind != Token::Kind::kWord) fail("BU_: expected a node name, got '" + t->text + "'");
          db_.nodes.push_back(t->text);
          ++pos_;
        }
      } else if (keyword == "CM_") {
        parse_comment();
      } else if (keyword == "VAL_TABLE_") {
        parse_value_table();
      } else if (keyword == "VAL_") {
        parse_values();
      } else if (keyword == "SIG_VALTYPE_") {
        parse_value_type();
      } else if (keyword == "BS_") {
        // bit timing: obsolete, empty in practice
      } else if (is_keyword(keyword)) {
        ++db_.skipped_statements;
      } else {
        fail("not a DBC statement: '" +
             (toks_[0].text.size() > 40 ? toks_[0].text.substr(0, 40) + "..." : toks_[0].text) + "'");
      }
    }
    if (input_.bad()) fail("read error");
    db_.reindex();
    return std::move(db_);
  }

 private:
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

  [[noreturn]] void fail(const std::string& what) const {
    throw DbcError(source_ + ":" + std::to_string(stmt_line_) + ": " + what);
  }

  const Token* peek() const noexcept { return pos_ < toks_.size() ? &toks_[pos_] : nullptr; }

  bool at_end_of_statement() const noexcept {
    const Token* t = peek();
    return t == nullptr || (t->kind == Token::Kind::kPunct && t->text == ";");
  }

  std::string describe_next() const {
    const Token* t = peek();
    if (t == nullptr) return "end of statement";
    if (t->kind == Token::Kind::kString) return "\"" + t->text + "\"";
    return "'" + t->text + "'";
  }

  std::string expect_word(const char* what) {
    const Token* t = peek();
    if (t == nullptr || t->kind != Token::Kind::kWord)
      fail(std::string("expected ") + what + ", got " + describe_next());
    ++pos_;
    return t->text;
  }

  std::string expect_string(const char* what) {
    const Token* t = peek();
    if (t == nullptr || t->kind != Token::Kind::kString) {
      fail(std::string("expected ") + what + " (a quoted string), got " + describe_next());
    }
    ++pos_;
    return t->text;
  }

  void expect_punct(char c, const char* where) {
    const Token* t = peek();
    if (t == nullptr || t->kind != Token::Kind::kPunct || t->text[0] != c) {
      fail(std::string("expected '") + c + "' " + where + ", got " + describe_next());
    }
    ++pos_;
  }

  double expect_double(const char* what) {
    const std::string w = expect_word(what);
    double v = 0;
    if (!parse_double(w, v)) fail(std::string(what) + ": '" + w + "' is not a finite number");
    return v;
  }

  std::uint64_t expect_uint(const char* what) {
    const std::string w = expect_word(what);
    std::uint64_t v = 0;
    if (!parse_uint(w, v)) fail(std::string(what) + ": '" + w + "' is not an unsigned integer");
    return v;
  }

  std::int64_t expect_int(const char* what) {
    const std::string w = expect_word(what);
    std::int64_t v = 0;
    if (!parse_int(w, v)) fail(std::string(what) + ": '" + w + "' is not an integer");
    return v;
  }

  void expect_end(const char* statement) {
    if (const Token* t = peek(); t != nullptr && t->kind == Token::Kind::kPunct && t->text == ";") ++pos_;
    if (peek() != nullptr) fail(std::string(statement) + ": unexpected " + describe_next());
  }

  /// Splits a raw BO_ id into (id, extended); fails on ids no frame can carry.
  void decode_message_id(std::uint64_t raw, DbcMessage& m) {
    constexpr std::uint64_t kExtendedFlag = 0x80000000ULL;
    if (raw > 0xFFFFFFFFULL) fail("message id " + std::to_string(raw) + " does not fit 32 bits");
    if (m.name == "VECTOR__INDEPENDENT_SIG_MSG") {
      m.pseudo = true;
      m.id = static_cast<std::uint32_t>(raw & kMaxExtendedId);
      m.extended = (raw & kExtendedFlag) != 0;
      return;
    }
    const std::uint64_t id = raw & ~kExtendedFlag;
    if (id > kMaxExtendedId) fail("message id " + std::to_string(raw) + " has bits set above the 29-bit id");
    m.id = static_cast<std::uint32_t>(id);
    // Bit 31 marks extended ids; an id above 0x7FF cannot be standard either way.
    m.extended = (raw & kExtendedFlag) != 0 || id > kMaxStandardId;
  }

  void parse_message() {
    DbcMessage m;
    m.line = stmt_line_;
    const std::uint64_t raw = expect_uint("message id");
    m.name = expect_word("message name");
    decode_message_id(raw, m);
    expect_punct(':', "after the message name");
    const std::uint64_t dlc = expect_uint("message length");
    if (dlc > kMaxFdLen) fail("message " + m.name + ": length " + std::to_string(dlc) + " above 64 bytes");
    m.dlc = static_cast<std::uint32_t>(dlc);
    if (const Token* t = peek(); t != nullptr && t->kind == Token::Kind::kWord) {
      m.transmitter = t->text;
      ++pos_;
    }
    expect_end("BO_");
    if (!m.pseudo && !message_ids_.insert(id_key(m.id, m.extended)).second) {
      fail("duplicate message id " + std::to_string(raw) + " (" + m.name + ")");
    }
    db_.messages.push_back(std::move(m));
    current_message_ = db_.messages.size() - 1;
    raw_index_.emplace(raw, current_message_);
  }

  void parse_signal() {
    if (current_message_ == kNone) fail("SG_ outside a message (no BO_ before it)");
    DbcMessage& m = db_.messages[current_message_];
    DbcSignal s;
    s.line = stmt_line_;
    s.name = expect_word("signal name");
    if (const Token* t = peek(); t != nullptr && t->kind == Token::Kind::kWord) {
      parse_mux(t->text, s);
      ++pos_;
    }
    expect_punct(':', "after the signal name");
    const std::uint64_t start = expect_uint("start bit");
    expect_punct('|', "between start bit and length");
    const std::uint64_t length = expect_uint("signal length");
    expect_punct('@', "before the byte order");
    const std::string order = expect_word("byte order and sign (e.g. 1+)");
    if (order.size() != 2 || (order[0] != '0' && order[0] != '1') || (order[1] != '+' && order[1] != '-')) {
      fail("signal " + s.name + ": byte order and sign must be 0+, 0-, 1+ or 1-, got '" + order + "'");
    }
    s.byte_order = order[0] == '1' ? ByteOrder::kIntel : ByteOrder::kMotorola;
    s.is_signed = order[1] == '-';
    expect_punct('(', "before the scale");
    s.scale = expect_double("scale");
    expect_punct(',', "between scale and offset");
    s.offset = expect_double("offset");
    expect_punct(')', "after the offset");
    expect_punct('[', "before the minimum");
    s.minimum = expect_double("minimum");
    expect_punct('|', "between minimum and maximum");
    s.maximum = expect_double("maximum");
    expect_punct(']', "after the maximum");
    s.unit = expect_string("unit");
    while (const Token* t = peek()) {
      if (t->kind == Token::Kind::kWord) {
        s.receivers.push_back(t->text);
      } else if (t->kind != Token::Kind::kPunct || t->text != ",") {
        fail("signal " + s.name + ": unexpected " + describe_next() + " in the receiver list");
      }
      ++pos_;
    }
    if (length == 0 || length > 64) fail("signal " + s.name + ": length " + std::to_string(length) + " not in 1..64");
    if (start >= kMaxPayloadBits)
      fail("signal " + s.name + ": start bit " + std::to_string(start) + " beyond 64 bytes");
    s.start_bit = static_cast<std::uint32_t>(start);
    s.length = static_cast<std::uint32_t>(length);
    if (s.byte_order == ByteOrder::kIntel) {
      if (start + length > kMaxPayloadBits) fail("signal " + s.name + ": bits run past 64 bytes");
    } else {
      const std::uint64_t msb_linear = (start / 8) * 8 + (7 - start % 8);
      if (msb_linear + length > kMaxPayloadBits) fail("signal " + s.name + ": bits run past 64 bytes");
    }
    if (m.find_signal(s.name) != nullptr) fail("message " + m.name + ": duplicate signal " + s.name);
    m.signals.push_back(std::move(s));
  }

  void parse_mux(const std::string& word, DbcSignal& s) {
    if (word == "M") {
      s.mux_role = MuxRole::kMultiplexor;
      return;
    }
    if (word.size() < 2 || word[0] != 'm') fail("signal " + s.name + ": bad multiplexer indicator '" + word + "'");
    std::string_view digits(word);
    digits.remove_prefix(1);
    if (digits.back() == 'M') {
      s.is_also_multiplexor = true;
      digits.remove_suffix(1);
    }
    std::uint64_t v = 0;
    if (!parse_uint(digits, v)) fail("signal " + s.name + ": bad multiplexer indicator '" + word + "'");
    s.mux_role = MuxRole::kMultiplexed;
    s.mux_value = v;
  }

  /// The message whose BO_ statement used `raw` (VAL_, CM_ and SIG_VALTYPE_ repeat BO_'s id).
  DbcMessage* message_by_raw_id(std::uint64_t raw) {
    const auto it = raw_index_.find(raw);
    return it == raw_index_.end() ? nullptr : &db_.messages[it->second];
  }

  DbcSignal* signal_by_raw_id(std::uint64_t raw, const std::string& name) {
    DbcMessage* m = message_by_raw_id(raw);
    if (m == nullptr) return nullptr;
    for (DbcSignal& s : m->signals) {
      if (s.name == name) return &s;
    }
    return nullptr;
  }

  void parse_comment() {
    const Token* t = peek();
    if (t != nullptr && t->kind == Token::Kind::kString) {
      db_.comment = expect_string("comment");
    } else {
      const std::string kind = expect_word("comment kind (BU_, BO_, SG_, EV_) or text");
      if (kind == "BO_") {
        const std::uint64_t raw = expect_uint("message id");
        const std::string text = expect_string("comment");
        if (DbcMessage* m = message_by_raw_id(raw)) {
          m->comment = text;
        } else {
          ++db_.dangling_references;
        }
      } else if (kind == "SG_") {
        const std::uint64_t raw = expect_uint("message id");
        const std::string name = expect_word("signal name");
        const std::string text = expect_string("comment");
        if (DbcSignal* s = signal_by_raw_id(raw, name)) {
          s->comment = text;
        } else {
          ++db_.dangling_references;
        }
      } else if (kind == "BU_" || kind == "EV_") {
        expect_word("name");
        expect_string("comment");
      } else {
        fail("CM_: unknown comment kind '" + kind + "'");
      }
    }
    expect_end("CM_");
  }

  std::map<std::int64_t, std::string> parse_pairs(const char* statement) {
    std::map<std::int64_t, std::string> table;
    while (!at_end_of_statement()) {
      const std::int64_t value = expect_int("value");
      table[value] = expect_string("value label");
    }
    expect_end(statement);
    return table;
  }

  void parse_value_table() {
    const std::string name = expect_word("value table name");
    db_.value_tables[name] = parse_pairs("VAL_TABLE_");
  }

  void parse_values() {
    const std::string first = expect_word("message id");
    std::uint64_t raw = 0;
    if (!parse_uint(first, raw)) {  // VAL_ <env var> ...: environment variables are not modelled
      parse_pairs("VAL_");
      ++db_.skipped_statements;
      return;
    }
    const std::string name = expect_word("signal name");
    auto table = parse_pairs("VAL_");
    if (DbcSignal* s = signal_by_raw_id(raw, name)) {
      s->value_table = std::move(table);
    } else {
      ++db_.dangling_references;
    }
  }

  void parse_value_type() {
    const std::uint64_t raw = expect_uint("message id");
    const std::string name = expect_word("signal name");
    if (const Token* t = peek(); t != nullptr && t->kind == Token::Kind::kPunct && t->text == ":") ++pos_;
    const std::uint64_t type = expect_uint("value type");
    expect_end("SIG_VALTYPE_");
    if (type > 2) fail("SIG_VALTYPE_: value type must be 0, 1 or 2, got " + std::to_string(type));
    DbcSignal* s = signal_by_raw_id(raw, name);
    if (s == nullptr) {
      ++db_.dangling_references;
      return;
    }
    s->value_type = static_cast<ValueType>(type);
    if (s->value_type == ValueType::kFloat32 && s->length != 32) fail("signal " + name + ": float needs 32 bits");
    if (s->value_type == ValueType::kFloat64 && s->length != 64) fail("signal " + name + ": double needs 64 bits");
  }

  std::istream& input_;
  std::string source_;
  DbcDatabase db_;
  std::uint32_t line_no_ = 0;
  std::uint32_t stmt_line_ = 0;
  std::vector<Token> toks_;
  std::size_t pos_ = 0;
  std::size_t current_message_ = kNone;
  std::set<std::uint64_t> message_ids_;
  std::unordered_map<std::uint64_t, std::size_t> raw_index_;
};

}  // namespace

DbcDatabase parse_dbc(std::istream& input, std::string_view source_name) { return Parser(input, source_name).run(); }

}  // namespace cooptraj::can
