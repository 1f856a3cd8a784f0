// Strict JSON parsing and the JSON decode source (json_internal.hpp).
#include <algorithm>
#include <cctype>
#include <iterator>

#include "json_internal.hpp"

namespace uwb::io::detail {
namespace {

// An input iterator over a char buffer that counts the newlines it has passed, so the parse
// callback knows the line the lexer is on.
struct LineCountingIter {
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;
  const char* p;
  std::size_t* newlines;
  reference operator*() const { return *p; }
  LineCountingIter& operator++() {
    if (*p == '\n') ++*newlines;
    ++p;
    return *this;
  }
  LineCountingIter operator++(int) {
    LineCountingIter c = *this;
    ++*this;
    return c;
  }
  bool operator==(const LineCountingIter& o) const { return p == o.p; }
};

// The key that precedes the first bare token (outside strings) for which `is_bad` holds.
template <class Pred>
std::optional<std::string> key_before_token(std::string_view s, Pred is_bad) {
  std::string key, str;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '"') {  // a string: remember it; it is a key if a ':' follows
      str.clear();
      for (++i; i < s.size() && s[i] != '"'; ++i) {
        if (s[i] == '\\') ++i;
        if (i < s.size()) str += s[i];
      }
      std::size_t j = i + 1;
      while (j < s.size() && std::isspace(static_cast<unsigned char>(s[j]))) ++j;
      if (j < s.size() && s[j] == ':') key = str;
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.') {
      std::size_t j = i;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '-' ||
                              s[j] == '+' || s[j] == '.'))
        ++j;
      if (is_bad(s.substr(i, j - i))) return key;
      i = j - 1;
    }
  }
  return std::nullopt;
}

bool is_nonfinite_word(std::string_view w) {
  if (!w.empty() && (w[0] == '-' || w[0] == '+')) w.remove_prefix(1);
  std::string l(w);
  std::transform(l.begin(), l.end(), l.begin(), [](unsigned char c) { return std::tolower(c); });
  return l == "nan" || l == "inf" || l == "infinity";
}

// `text` with every bare non-finite token (outside strings) replaced by null; the key each
// followed is appended to `keys`.
std::string null_nonfinite(std::string_view s, std::vector<std::string>& keys) {
  std::string out, key, str;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '"') {  // copy the string; it is a key if a ':' follows
      const std::size_t start = i;
      str.clear();
      for (++i; i < s.size() && s[i] != '"'; ++i) {
        if (s[i] == '\\') ++i;
        if (i < s.size()) str += s[i];
      }
      out.append(s.substr(start, i + 1 - start));
      std::size_t j = i + 1;
      while (j < s.size() && std::isspace(static_cast<unsigned char>(s[j]))) ++j;
      if (j < s.size() && s[j] == ':') key = str;
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.') {
      std::size_t j = i;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '-' ||
                              s[j] == '+' || s[j] == '.'))
        ++j;
      const std::string_view w = s.substr(i, j - i);
      if (is_nonfinite_word(w)) {
        out += "null";
        keys.push_back(key);
      } else {
        out.append(w);
      }
      i = j - 1;
    } else {
      out += c;
    }
  }
  return out;
}

std::string got(const json& v) {
  if (v.is_string()) return quote_msg(v.get_ref<const std::string&>());
  if (v.is_number_float()) return fmt_num(v.get<double>());
  if (v.is_number()) return v.dump();
  return v.type_name();
}

}  // namespace

bool unclosed_json(std::string_view s) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      ++depth;
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
  return in_string || depth > 0;
}

json parse_json(std::string_view text, std::string_view file, std::size_t first_line,
                bool multiline, std::vector<ObjectLines>* objects,
                std::vector<std::string>* nonfinite_keys) {
  std::size_t newlines = 0;
  std::size_t ignored_newlines = 0;
  std::size_t& counted = multiline ? newlines : ignored_newlines;
  // keys[d]: the keys seen so far in the open object whose keys arrive at callback depth d.
  std::vector<std::vector<std::pair<std::string, std::size_t>>> keys(kMaxDepth + 2);
  std::array<std::size_t, 3> open{};  // index in *objects of the open object at depth 0..2
  const auto cb = [&](int depth, json::parse_event_t ev, json& parsed) {
    const std::size_t line = first_line + newlines;
    switch (ev) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (depth >= kMaxDepth)
          fail(file, line, "", "malformed JSON: nested deeper than " + std::to_string(kMaxDepth) +
                                   " levels", "malformed");
        if (ev == json::parse_event_t::object_start) {
          keys[depth + 1].clear();
          if (objects && depth <= 2) {
            open[depth] = objects->size();
            objects->push_back({depth, line, {}});
          }
        }
        break;
      case json::parse_event_t::key:
        keys[depth].emplace_back(parsed.get<std::string>(), line);
        if (objects && depth <= 3) (*objects)[open[depth - 1]].key_lines[keys[depth].back().first] = line;
        break;
      case json::parse_event_t::object_end:
        if (auto& k = keys[depth + 1]; parsed.size() != k.size()) {
          std::stable_sort(k.begin(), k.end(),
                           [](const auto& a, const auto& b) { return a.first < b.first; });
          const auto d = std::adjacent_find(k.begin(), k.end(), [](const auto& a, const auto& b) {
            return a.first == b.first;
          });
          fail(file, d == k.end() ? line : (d + 1)->second, d == k.end() ? "" : d->first,
               "field appears more than once", "duplicate-field");
        }
        break;
      default:
        break;
    }
    return true;
  };
  try {
    return json::parse(LineCountingIter{text.data(), &counted},
                       LineCountingIter{text.data() + text.size(), &counted}, cb);
  } catch (const json::parse_error& e) {
    const std::size_t at = std::min<std::size_t>(e.byte, text.size());
    const std::size_t line =
        first_line +
        (multiline ? static_cast<std::size_t>(std::count(text.begin(), text.begin() + at, '\n')) : 0);
    if (auto key = key_before_token(text, is_nonfinite_word)) {
      if (nonfinite_keys) {  // read the tokens as null; a second failure is reported as it is
        std::vector<std::string> keys;
        const std::string nulled = null_nonfinite(text, keys);
        json j = parse_json(nulled, file, first_line, multiline, objects);
        nonfinite_keys->insert(nonfinite_keys->end(), keys.begin(), keys.end());
        return j;
      }
      fail(file, line, *key, "must be finite (NaN and Infinity are not JSON numbers)",
           "non-finite");
    }
    std::string msg = e.what();
    const auto colon = msg.find(": ", msg.find("parse error"));
    msg = colon == std::string::npos ? msg : msg.substr(colon + 2);
    if (msg.size() > 160) msg = msg.substr(0, 157) + "...";
    fail(file, line, "", "malformed JSON: " + msg, "malformed");
  } catch (const json::out_of_range& e) {  // 406: a number that overflows a double
    const std::string msg = e.what();
    const auto a = msg.find('\''), b = msg.rfind('\'');
    const std::string token = a < b ? msg.substr(a + 1, b - a - 1) : std::string();
    const auto key = key_before_token(text, [&](std::string_view w) { return w == token; });
    fail(file, first_line + newlines, key.value_or(""),
         "must be finite (got " + token.substr(0, 40) + ", beyond the range of a double)",
         "non-finite");
  } catch (const json::exception& e) {
    fail(file, first_line + newlines, "", std::string("malformed JSON: ") + e.what(), "malformed");
  }
}

void append_json_string(std::string& out, std::string_view s) {
  out += '"';
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\u00";
      out += kHex[u >> 4];
      out += kHex[u & 0xf];
    } else {
      out += c;
    }
  }
  out += '"';
}

void JsonSource::fail(std::string_view field, std::string rule, std::string_view kind) const {
  std::size_t line = line_;
  if (key_lines_) {
    const auto it = key_lines_->find(field.substr(0, field.find('[')));
    if (it != key_lines_->end()) line = it->second;
  }
  detail::fail(file_, line, prefix_ + std::string(field), std::move(rule), kind);
}

const json* JsonSource::opt(std::string_view f) const {
  const auto it = obj_.find(f);
  if (it == obj_.end()) return nullptr;
  if (it->is_null()) {
    note(f);
    return nullptr;
  }
  return &*it;
}

bool JsonSource::missing_string(const json& v) const {
  if (!notes_ || !v.is_string()) return false;
  const std::string& s = v.get_ref<const std::string&>();
  return s.empty() || is_nonfinite_word(s);
}

const json& JsonSource::req(std::string_view f) const {
  const auto it = obj_.find(f);
  if (it == obj_.end()) fail(f, std::string(kMissing), "missing-field");
  return *it;
}

double JsonSource::as_num(std::string_view f, const json& v) const {
  if (v.is_null() && notes_) {  // a bare NaN / Infinity token that parse_json read as null
    const std::string key(f.substr(0, f.find('[')));
    const auto& k = notes_->nonfinite_keys;
    if (std::find(k.begin(), k.end(), key) != k.end())
      fail(f, "must be finite (NaN and Infinity are not JSON numbers)", "non-finite");
  }
  if (!v.is_number()) fail(f, "must be a number (got " + got(v) + ")", "wrong-type");
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(f, "must be finite (got " + fmt_num(d) + ")", "non-finite");
  return d;
}

std::int64_t JsonSource::as_int(std::string_view f, const json& v) const {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(INT64_MAX))
      fail(f, "must fit a 64-bit signed integer (got " + v.dump() + ")", "out-of-range");
    return static_cast<std::int64_t>(u);
  }
  if (v.is_number_integer()) return v.get<std::int64_t>();
  fail(f, "must be an integer (got " + got(v) + ")", "wrong-type");
}

std::string JsonSource::as_str(std::string_view f, const json& v) const {
  if (!v.is_string()) fail(f, "must be a string (got " + got(v) + ")", "wrong-type");
  return v.get<std::string>();
}

std::string JsonSource::id(std::string_view f) const {
  std::string s = text(f);
  if (const std::string rule = name_rule(s); !rule.empty()) fail(f, rule, "bad-value");
  return s;
}

std::optional<std::vector<double>> JsonSource::opt_arr(std::string_view f) const {
  const json* v = opt(f);
  if (!v) return std::nullopt;
  if (!v->is_array()) fail(f, "must be an array of numbers (got " + got(*v) + ")", "wrong-type");
  std::vector<double> out;
  out.reserve(v->size());
  for (std::size_t i = 0; i < v->size(); ++i)
    out.push_back(as_num(std::string(f) + "[" + std::to_string(i) + "]", (*v)[i]));
  return out;
}

CovUpper JsonSource::cov() const {
  const json& v = req("cov");
  if (!v.is_array() || v.size() != 6)
    fail("cov", "must be an array of 6 numbers (xx, xy, xz, yy, yz, zz), got " +
                    (v.is_array() ? std::to_string(v.size()) + " elements" : got(v)),
         "wrong-type");
  CovUpper c;
  for (int i = 0; i < 6; ++i) c(i) = as_num(cov_field(i), v[static_cast<std::size_t>(i)]);
  return c;
}

void JsonSource::payload(RxPayload& out) const {
  for (auto it = obj_.begin(); it != obj_.end(); ++it) {
    const std::string& k = it.key();
    if (k == "type" || is_field(kRxIndex, k, false)) continue;
    if (const std::string rule = name_rule(k); !rule.empty())
      fail(k, "payload key " + rule, "bad-value");
    if (notes_ && (it->is_null() || missing_string(*it))) {  // a reading that is not a number
      note(k);
      continue;
    }
    if (!it->is_number())
      fail(k, "unknown field (rx payload fields must be numbers, got " + got(*it) + ")",
           "unknown-field");
    out.emplace(k, as_num(k, *it));
  }
}

}  // namespace uwb::io::detail
