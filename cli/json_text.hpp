// The JSON the verbs print (`--json`) or hand to their figure scripts: numbers at full
// precision, null where a value is undefined (NaN), strings escaped so that the text is
// also safe inside an HTML <script> element (the report embeds it): <, > and & are written
// as \u escapes, as are the line separators U+2028 and U+2029.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace chute::cli {

inline std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

inline std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    // U+2028 and U+2029 (E2 80 A8/A9): valid in JSON, line ends in older JavaScript.
    if (c == 0xE2 && i + 2 < s.size() && static_cast<unsigned char>(s[i + 1]) == 0x80 &&
        (static_cast<unsigned char>(s[i + 2]) == 0xA8 ||
         static_cast<unsigned char>(s[i + 2]) == 0xA9)) {
      out += static_cast<unsigned char>(s[i + 2]) == 0xA8 ? "\\u2028" : "\\u2029";
      i += 2;
      continue;
    }
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20 || c == '<' || c == '>' || c == '&' || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

// [f(v[0]),f(v[1]),...]
template <class T, class F>
std::string json_array(const std::vector<T>& v, F f) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) out += ',';
    out += f(v[i]);
  }
  return out + "]";
}

inline std::string json_array(const std::vector<double>& v) {
  return json_array(v, json_number);
}

// {"key":value,...} in the order the fields are added.
class JsonObject {
 public:
  JsonObject& text(std::string_view key, std::string_view value) {
    return raw(key, json_string(value));
  }
  // A string, or null when absent.
  JsonObject& text_or_null(std::string_view key, const std::optional<std::string>& value) {
    return raw(key, value ? json_string(*value) : "null");
  }
  JsonObject& number(std::string_view key, double value) { return raw(key, json_number(value)); }
  JsonObject& count(std::string_view key, std::uint64_t value) {
    return raw(key, std::to_string(value));
  }
  JsonObject& count_or_null(std::string_view key, const std::optional<std::uint64_t>& value) {
    return raw(key, value ? std::to_string(*value) : "null");
  }
  JsonObject& flag(std::string_view key, bool value) { return raw(key, value ? "true" : "false"); }
  JsonObject& null(std::string_view key) { return raw(key, "null"); }
  // `json` must already be JSON (an object, an array).
  JsonObject& raw(std::string_view key, const std::string& json) {
    if (!body_.empty()) body_ += ',';
    body_ += json_string(key);
    body_ += ':';
    body_ += json;
    return *this;
  }
  std::string str() const { return "{" + body_ + "}"; }

 private:
  std::string body_;
};

// [a,b,...] of JSON texts added one by one; `separator` between them (",\n " puts one
// element per line).
class JsonArray {
 public:
  explicit JsonArray(std::string separator = ",") : separator_(std::move(separator)) {}
  JsonArray& add(const std::string& json) {
    if (!body_.empty()) body_ += separator_;
    body_ += json;
    return *this;
  }
  std::string str() const { return "[" + body_ + "]"; }

 private:
  std::string separator_;
  std::string body_;
};

}  // namespace chute::cli
