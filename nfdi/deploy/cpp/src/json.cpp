#include "json.hpp"

#include <charconv>
#include <cstdio>
#include <cstring>

namespace nfdi {

class JsonParser {
 public:
  explicit JsonParser(const std::string& text) : s_(text) {}

  Json document() {
    Json value = parse_value(0);
    skip_space();
    if (i_ != s_.size()) fail("text after the JSON value");
    return value;
  }

 private:
  const std::string& s_;
  size_t i_ = 0;

  [[noreturn]] void fail(const std::string& what) const {
    size_t line = 1, column = 1;
    for (size_t j = 0; j < i_ && j < s_.size(); ++j) {
      if (s_[j] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    throw JsonError("invalid JSON at line " + std::to_string(line) + ", column " +
                    std::to_string(column) + ": " + what);
  }

  void skip_space() {
    while (i_ < s_.size() &&
           (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r'))
      ++i_;
  }

  bool literal(const char* word) {
    size_t len = std::strlen(word);
    if (s_.compare(i_, len, word) != 0) return false;
    i_ += len;
    return true;
  }

  Json parse_value(int depth) {
    if (depth > 64) fail("nested too deeply");
    skip_space();
    if (i_ >= s_.size()) fail("unexpected end of text");
    Json v;
    char c = s_[i_];
    if (c == '{') {
      parse_object(v, depth);
    } else if (c == '[') {
      parse_array(v, depth);
    } else if (c == '"') {
      v.kind_ = Json::Kind::String;
      v.string_ = parse_string();
    } else if (literal("true")) {
      v.kind_ = Json::Kind::Bool;
      v.bool_ = true;
    } else if (literal("false")) {
      v.kind_ = Json::Kind::Bool;
    } else if (literal("null")) {
      v.kind_ = Json::Kind::Null;
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      parse_number(v);
    } else {
      fail(std::string("unexpected character '") + c + "'");
    }
    return v;
  }

  void parse_object(Json& v, int depth) {
    v.kind_ = Json::Kind::Object;
    ++i_;
    skip_space();
    if (i_ < s_.size() && s_[i_] == '}') {
      ++i_;
      return;
    }
    for (;;) {
      skip_space();
      if (i_ >= s_.size() || s_[i_] != '"') fail("expected a member name in quotes");
      std::string key = parse_string();
      skip_space();
      if (i_ >= s_.size() || s_[i_] != ':') fail("expected ':' after member \"" + key + "\"");
      ++i_;
      if (v.index_.count(key)) fail("member \"" + key + "\" given twice");
      v.index_[key] = v.items_.size();
      v.keys_.push_back(key);
      v.items_.push_back(parse_value(depth + 1));
      skip_space();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == '}') {
        ++i_;
        return;
      }
      fail("expected ',' or '}' in an object");
    }
  }

  void parse_array(Json& v, int depth) {
    v.kind_ = Json::Kind::Array;
    ++i_;
    skip_space();
    if (i_ < s_.size() && s_[i_] == ']') {
      ++i_;
      return;
    }
    for (;;) {
      v.items_.push_back(parse_value(depth + 1));
      skip_space();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == ']') {
        ++i_;
        return;
      }
      fail("expected ',' or ']' in an array");
    }
  }

  static void append_utf8(std::string& out, unsigned long cp) {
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

  unsigned long hex4() {
    if (i_ + 4 > s_.size()) fail("truncated \\u escape");
    unsigned long cp = 0;
    for (int j = 0; j < 4; ++j) {
      char h = s_[i_++];
      cp <<= 4;
      if (h >= '0' && h <= '9') cp |= static_cast<unsigned long>(h - '0');
      else if (h >= 'a' && h <= 'f') cp |= static_cast<unsigned long>(h - 'a' + 10);
      else if (h >= 'A' && h <= 'F') cp |= static_cast<unsigned long>(h - 'A' + 10);
      else fail("bad hex digit in a \\u escape");
    }
    return cp;
  }

  std::string parse_string() {
    ++i_;  // opening quote
    std::string out;
    for (;;) {
      if (i_ >= s_.size()) fail("unterminated string");
      char c = s_[i_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (i_ >= s_.size()) fail("unterminated escape");
      char e = s_[i_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          unsigned long cp = hex4();
          if (cp >= 0xD800 && cp < 0xDC00) {  // a surrogate pair
            if (i_ + 2 > s_.size() || s_[i_] != '\\' || s_[i_ + 1] != 'u')
              fail("lone high surrogate in a \\u escape");
            i_ += 2;
            unsigned long lo = hex4();
            if (lo < 0xDC00 || lo >= 0xE000) fail("bad low surrogate in a \\u escape");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          } else if (cp >= 0xDC00 && cp < 0xE000) {
            fail("lone low surrogate in a \\u escape");
          }
          append_utf8(out, cp);
          break;
        }
        default: fail(std::string("bad escape \\") + e);
      }
    }
  }

  void parse_number(Json& v) {
    size_t start = i_;
    bool integer = true;
    if (s_[i_] == '-') ++i_;
    auto digits = [&]() {
      size_t d = i_;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
      if (i_ == d) fail("expected a digit");
    };
    if (i_ < s_.size() && s_[i_] == '0') {
      ++i_;
    } else {
      digits();
    }
    if (i_ < s_.size() && s_[i_] == '.') {
      integer = false;
      ++i_;
      digits();
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      integer = false;
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      digits();
    }
    // from_chars: correctly rounded and independent of the caller's locale (strtod is not)
    double value = 0.0;
    auto [end, ec] = std::from_chars(s_.data() + start, s_.data() + i_, value);
    if (end != s_.data() + i_ || (ec != std::errc() && ec != std::errc::result_out_of_range))
      fail("bad number '" + s_.substr(start, i_ - start) + "'");
    if (ec == std::errc::result_out_of_range)
      fail("number '" + s_.substr(start, i_ - start) + "' out of the range of a double");
    v.kind_ = Json::Kind::Number;
    v.number_ = value;
    v.integer_ = integer;
  }
};

Json Json::parse(const std::string& text) { return JsonParser(text).document(); }

static const char* kind_name(Json::Kind k) {
  switch (k) {
    case Json::Kind::Null: return "null";
    case Json::Kind::Bool: return "a boolean";
    case Json::Kind::Number: return "a number";
    case Json::Kind::String: return "a string";
    case Json::Kind::Array: return "an array";
    case Json::Kind::Object: return "an object";
  }
  return "?";
}

std::string Json::describe() const {
  switch (kind_) {
    case Kind::String: return "\"" + string_ + "\"";
    case Kind::Bool: return bool_ ? "true" : "false";
    case Kind::Null: return "null";
    case Kind::Number: {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.17g", number_);
      return buf;
    }
    default: return kind_name(kind_);
  }
}

double Json::number(const std::string& where) const {
  if (kind_ != Kind::Number)
    throw JsonError(where + " must be a number, got " + describe());
  return number_;
}

bool Json::boolean(const std::string& where) const {
  if (kind_ != Kind::Bool) throw JsonError(where + " must be true or false, got " + describe());
  return bool_;
}

const std::string& Json::string(const std::string& where) const {
  if (kind_ != Kind::String) throw JsonError(where + " must be a string, got " + describe());
  return string_;
}

const std::vector<Json>& Json::array(const std::string& where) const {
  if (kind_ != Kind::Array) throw JsonError(where + " must be an array, got " + describe());
  return items_;
}

bool Json::has(const std::string& key) const {
  return kind_ == Kind::Object && index_.count(key) > 0;
}

const Json& Json::at(const std::string& key, const std::string& where) const {
  if (kind_ != Kind::Object) throw JsonError(where + " must be an object, got " + describe());
  auto it = index_.find(key);
  if (it == index_.end()) throw JsonError(where + " has no field \"" + key + "\"");
  return items_[it->second];
}

}  // namespace nfdi
