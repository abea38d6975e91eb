// isect/io/float_text.h — floats as text: strict parsing and printing that round-trips.
//
// Accepted syntax: an optional sign, then either a decimal float (`1`, `-2.5e-3`, `.5`) or a C99
// hex float with a `0x`/`0X` prefix (`0x1.8p+1`, `-0x0p+0`, `0x1p-149`), or — only where the caller
// allows non-finite values — `inf`, `infinity`, `nan`, `nan(…)` in any case. The whole text must
// be the number: no blanks, no trailing characters. Values whose magnitude rounds to zero from a
// nonzero decimal or exceeds the float range are out of range (an error, not a silent 0 or inf);
// subnormals are fine. Rounding is to nearest, directly from the text (never through double).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace isect::io {

enum class NonFinite : bool { kReject, kAccept };

/// Result of parse_float: a value, or the reason the text is not a float.
struct FloatParse {
  float value = 0.0f;
  std::string_view error;  ///< empty on success; otherwise a short lowercase reason
  bool ok() const { return error.empty(); }
};

/// Parses the whole of `text` as a float (see the file comment for the syntax).
FloatParse parse_float(std::string_view text, NonFinite non_finite = NonFinite::kReject);

enum class FloatFormat : bool {
  kShortest,  ///< shortest decimal that reads back to the same float (`0.1`, `1e+10`, `-0`)
  kHex,       ///< C99 hex float as printf("%a") prints the value (`0x1.99999ap-4`, `-0x0p+0`)
};

/// Text for `v` that parse_float reads back bit-exactly (NaN payloads aside): `inf`, `-inf`, `nan`.
std::string format_float(float v, FloatFormat format = FloatFormat::kShortest);

/// Appends format_float(v, format) to `out`, for writers that build large outputs.
void append_float(std::string& out, float v, FloatFormat format);

}  // namespace isect::io
