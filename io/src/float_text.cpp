// Float parsing and printing on top of std::from_chars / std::to_chars, which round correctly
// and never depend on the C locale.
#include "isect/io/float_text.h"

#include <charconv>
#include <cmath>
#include <system_error>

namespace isect::io {

namespace {

bool is_hex_digit(char c) {
  return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
}
bool is_digit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

FloatParse parse_float(std::string_view text, NonFinite non_finite) {
  if (text.empty()) return {0.0f, "empty number"};
  std::string_view body = text;
  bool negative = false;
  if (body.front() == '+' || body.front() == '-') {
    negative = body.front() == '-';
    body.remove_prefix(1);
  }
  std::chars_format format = std::chars_format::general;
  if (body.size() >= 2 && body[0] == '0' && (body[1] == 'x' || body[1] == 'X')) {
    body.remove_prefix(2);
    format = std::chars_format::hex;
    // from_chars would otherwise accept a second sign after the prefix ("0x-1p0").
    if (body.empty() || !(is_hex_digit(body.front()) || body.front() == '.')) return {0.0f, "not a number"};
  } else {
    // A second sign ("--1", "+-1") would also slip through from_chars, and so would a bare exponent.
    if (body.empty() || body.front() == '+' || body.front() == '-') return {0.0f, "not a number"};
    if (!(is_digit(body.front()) || body.front() == '.')) {
      // Only the words inf, infinity and nan(...) remain legal here; from_chars decides which.
      const char c = static_cast<char>(body.front() | 0x20);
      if (c != 'i' && c != 'n') return {0.0f, "not a number"};
    }
  }
  float v = 0.0f;
  const auto [end, ec] = std::from_chars(body.data(), body.data() + body.size(), v, format);
  if (ec == std::errc::result_out_of_range) return {0.0f, "out of float range"};
  if (ec != std::errc() || end == body.data()) return {0.0f, "not a number"};
  if (end != body.data() + body.size()) return {0.0f, "trailing characters after number"};
  if (!std::isfinite(v) && non_finite == NonFinite::kReject) return {0.0f, "non-finite value not allowed"};
  return {negative ? -v : v, {}};
}

void append_float(std::string& out, float v, FloatFormat format) {
  char buf[64];
  char* p = buf;
  if (format == FloatFormat::kHex && std::isfinite(v)) {
    if (std::signbit(v)) *p++ = '-';
    *p++ = '0';
    *p++ = 'x';
    // Through double so subnormals come out normalized (0x1p-149), exactly as %a prints them.
    const auto r = std::to_chars(p, buf + sizeof buf, std::fabs(static_cast<double>(v)), std::chars_format::hex);
    p = r.ptr;
  } else if (std::isnan(v)) {
    // One spelling for every NaN: payloads and signs carry no meaning in this project.
    for (char c : std::string_view("nan")) *p++ = c;
  } else {
    p = std::to_chars(p, buf + sizeof buf, v).ptr;
  }
  out.append(buf, p);
}

std::string format_float(float v, FloatFormat format) {
  std::string s;
  append_float(s, v, format);
  return s;
}

}  // namespace isect::io
