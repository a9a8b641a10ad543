#include "cf/io/json_locator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace cf::io {

namespace {

bool is_continuation(char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; }

TextPosition position_from(std::string_view text, std::size_t line_start, int line, std::size_t offset) {
  TextPosition p;
  p.line = line;
  p.column = 1;
  for (std::size_t k = line_start; k < offset && k < text.size(); ++k)
    if (!is_continuation(text[k])) ++p.column;
  return p;
}

void append_utf8(std::string& out, unsigned cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

}  // namespace

TextPosition position_of_offset(std::string_view text, std::size_t offset) {
  std::size_t line_start = 0;
  int line = 1;
  const std::size_t end = std::min(offset, text.size());
  for (std::size_t k = 0; k < end; ++k) {
    if (text[k] == '\n') {
      ++line;
      line_start = k + 1;
    }
  }
  return position_from(text, line_start, line, offset);
}

std::string json_pointer_escape(std::string_view token) {
  std::string out;
  out.reserve(token.size());
  for (char c : token) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

// A recursive-descent scanner over the JSON grammar (RFC 8259) that records where every value starts.
// It does not build values; strings are decoded only for member keys.
class JsonScanner {
 public:
  JsonScanner(std::string_view text, std::map<std::string, JsonLocator::Entry>& entries,
              std::map<std::size_t, std::string>& non_finite)
      : t_(text), entries_(entries), non_finite_(non_finite) {}

  bool run() {
    std::string ptr;
    if (t_.substr(0, 3) == "\xEF\xBB\xBF") i_ = 3;  // UTF-8 byte order mark, as nlohmann::json skips it
    skip_ws();
    if (!value(ptr, std::nullopt, 0)) return false;
    skip_ws();
    return i_ == t_.size();
  }

 private:
  static constexpr int kMaxDepth = 1000;

  void skip_ws() {
    while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\t' || t_[i_] == '\n' || t_[i_] == '\r')) ++i_;
  }
  bool eat(char c) {
    if (i_ < t_.size() && t_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  bool literal(std::string_view word) {
    if (t_.substr(i_, word.size()) != word) return false;
    i_ += word.size();
    return true;
  }

  bool value(std::string& ptr, std::optional<std::size_t> key_offset, int depth) {
    if (i_ >= t_.size() || depth > kMaxDepth) return false;
    entries_[ptr] = JsonLocator::Entry{i_, key_offset};
    switch (t_[i_]) {
      case '{': return object(ptr, depth);
      case '[': return array(ptr, depth);
      case '"': return string(nullptr);
      case 't': return literal("true");
      case 'f': return literal("false");
      case 'n': return literal("null");
      default: return number(ptr);
    }
  }

  bool object(std::string& ptr, int depth) {
    ++i_;  // '{'
    skip_ws();
    if (eat('}')) return true;
    while (true) {
      skip_ws();
      const std::size_t key_offset = i_;
      std::string key;
      if (i_ >= t_.size() || t_[i_] != '"' || !string(&key)) return false;
      skip_ws();
      if (!eat(':')) return false;
      skip_ws();
      const std::size_t len = ptr.size();
      ptr += '/';
      ptr += json_pointer_escape(key);
      if (!value(ptr, key_offset, depth + 1)) return false;
      ptr.resize(len);
      skip_ws();
      if (eat('}')) return true;
      if (!eat(',')) return false;
    }
  }

  bool array(std::string& ptr, int depth) {
    ++i_;  // '['
    skip_ws();
    if (eat(']')) return true;
    for (std::size_t index = 0;; ++index) {
      skip_ws();
      const std::size_t len = ptr.size();
      ptr += '/';
      ptr += std::to_string(index);
      if (!value(ptr, std::nullopt, depth + 1)) return false;
      ptr.resize(len);
      skip_ws();
      if (eat(']')) return true;
      if (!eat(',')) return false;
    }
  }

  // Scans a string starting at '"'; decodes it into *out when out != nullptr.
  bool string(std::string* out) {
    ++i_;  // '"'
    while (i_ < t_.size()) {
      const char c = t_[i_++];
      if (c == '"') return true;
      if (static_cast<unsigned char>(c) < 0x20) return false;
      if (c != '\\') {
        if (out) *out += c;
        continue;
      }
      if (i_ >= t_.size()) return false;
      const char e = t_[i_++];
      char plain = 0;
      switch (e) {
        case '"': plain = '"'; break;
        case '\\': plain = '\\'; break;
        case '/': plain = '/'; break;
        case 'b': plain = '\b'; break;
        case 'f': plain = '\f'; break;
        case 'n': plain = '\n'; break;
        case 'r': plain = '\r'; break;
        case 't': plain = '\t'; break;
        case 'u': {
          unsigned cp = 0;
          if (!hex4(cp)) return false;
          if (cp >= 0xD800 && cp <= 0xDBFF) {  // surrogate pair
            unsigned lo = 0;
            if (!literal("\\u") || !hex4(lo) || lo < 0xDC00 || lo > 0xDFFF) return false;
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          }
          if (out) append_utf8(*out, cp);
          continue;
        }
        default: return false;
      }
      if (out) *out += plain;
    }
    return false;
  }

  bool hex4(unsigned& cp) {
    if (i_ + 4 > t_.size()) return false;
    for (int k = 0; k < 4; ++k) {
      const char h = t_[i_++];
      cp <<= 4;
      if (h >= '0' && h <= '9')
        cp |= static_cast<unsigned>(h - '0');
      else if (h >= 'a' && h <= 'f')
        cp |= static_cast<unsigned>(h - 'a' + 10);
      else if (h >= 'A' && h <= 'F')
        cp |= static_cast<unsigned>(h - 'A' + 10);
      else
        return false;
    }
    return true;
  }

  static bool digit(char c) { return c >= '0' && c <= '9'; }

  bool number(const std::string& ptr) {
    const std::size_t start = i_;
    eat('-');
    if (i_ >= t_.size() || !digit(t_[i_])) return false;
    if (!eat('0'))
      while (i_ < t_.size() && digit(t_[i_])) ++i_;
    if (eat('.')) {
      if (i_ >= t_.size() || !digit(t_[i_])) return false;
      while (i_ < t_.size() && digit(t_[i_])) ++i_;
    }
    if (i_ < t_.size() && (t_[i_] == 'e' || t_[i_] == 'E')) {
      ++i_;
      if (!eat('+')) eat('-');
      if (i_ >= t_.size() || !digit(t_[i_])) return false;
      while (i_ < t_.size() && digit(t_[i_])) ++i_;
    }
    const std::string literal_text(t_.substr(start, i_ - start));
    if (!std::isfinite(std::strtod(literal_text.c_str(), nullptr))) non_finite_[start] = ptr;
    return true;
  }

  std::string_view t_;
  std::size_t i_ = 0;
  std::map<std::string, JsonLocator::Entry>& entries_;
  std::map<std::size_t, std::string>& non_finite_;
};

JsonLocator::JsonLocator(std::string_view text) : text_(text) {
  line_starts_.push_back(0);
  for (std::size_t k = 0; k < text.size(); ++k)
    if (text[k] == '\n') line_starts_.push_back(k + 1);
  complete_ = JsonScanner(text, entries_, non_finite_).run();
}

TextPosition JsonLocator::position(std::size_t offset) const {
  const auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), offset);
  const std::size_t line_index = static_cast<std::size_t>(it - line_starts_.begin()) - 1;
  return position_from(text_, line_starts_[line_index], static_cast<int>(line_index) + 1, offset);
}

std::optional<TextPosition> JsonLocator::value(std::string_view pointer) const {
  const auto it = entries_.find(std::string(pointer));
  if (it == entries_.end()) return std::nullopt;
  return position(it->second.value_offset);
}

std::optional<TextPosition> JsonLocator::key(std::string_view pointer) const {
  const auto it = entries_.find(std::string(pointer));
  if (it == entries_.end() || !it->second.key_offset) return std::nullopt;
  return position(*it->second.key_offset);
}

TextPosition JsonLocator::nearest(std::string_view pointer) const {
  std::string p(pointer);
  while (true) {
    const auto it = entries_.find(p);
    if (it != entries_.end()) return position(it->second.value_offset);
    if (p.empty()) return TextPosition{};
    const std::size_t slash = p.rfind('/');
    p.resize(slash == std::string::npos ? 0 : slash);
  }
}

std::string JsonLocator::number_text(std::size_t offset) const {
  std::size_t end = offset;
  while (end < text_.size() && std::string_view("+-.0123456789eE").find(text_[end]) != std::string_view::npos) ++end;
  return std::string(text_.substr(offset, end - offset));
}

}  // namespace cf::io
