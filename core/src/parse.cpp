#include <fmt/format.h>

#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <sens/error.hpp>
#include <sens/parse.hpp>
#include <string>

SENS_BEGIN_NAMESPACE

namespace {

std::string_view trimmed(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

bool digit(char c) { return c >= '0' && c <= '9'; }

// Whether s is [+-] (digits [. digits*] | . digits) [(e|E) [+-] digits]; *nonzero: a mantissa
// digit other than 0.
bool decimal_literal(std::string_view s, bool* nonzero) {
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t mantissa = 0;
  *nonzero = false;
  for (; i < s.size() && digit(s[i]); ++i, ++mantissa) *nonzero = *nonzero || s[i] != '0';
  if (i < s.size() && s[i] == '.') {
    for (++i; i < s.size() && digit(s[i]); ++i, ++mantissa) *nonzero = *nonzero || s[i] != '0';
  }
  if (mantissa == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    std::size_t exponent = 0;
    for (; i < s.size() && digit(s[i]); ++i) ++exponent;
    if (exponent == 0) return false;
  }
  return i == s.size();
}

}  // namespace

double parse_real(std::string_view raw, std::string_view what) {
  const std::string_view text = trimmed(raw);
  if (text.empty())
    throw Error(ErrorKind::invalid_input, fmt::format("{}: expected a number, but an empty value was given", what));
  bool nonzero = false;
  if (text.find('\0') != std::string_view::npos || !decimal_literal(text, &nonzero))
    throw Error(ErrorKind::invalid_input,
                fmt::format("{}: '{}' is not a decimal number", what, std::string(raw.substr(0, 64))));
  const std::string copy(text);
  errno = 0;
  const double v = std::strtod(copy.c_str(), nullptr);
  if (!std::isfinite(v)) throw Error(ErrorKind::invalid_input, fmt::format("{}: '{}' overflows a double", what, copy));
  if (nonzero && (v == 0.0 || std::fpclassify(v) == FP_SUBNORMAL))
    throw Error(ErrorKind::invalid_input, fmt::format("{}: '{}' underflows to {}{} (the smallest normal double is {})",
                                                      what, copy, v == 0.0 ? "" : "the subnormal ", v, DBL_MIN));
  return v;
}

long parse_integer(std::string_view raw, std::string_view what, long min, long max) {
  const std::string_view text = trimmed(raw);
  std::size_t i = (!text.empty() && (text[0] == '+' || text[0] == '-')) ? 1 : 0;
  bool ok = i < text.size();
  for (std::size_t k = i; k < text.size(); ++k) ok = ok && digit(text[k]);
  long v = 0;
  if (ok) {
    const std::string copy(text);
    errno = 0;
    v = std::strtol(copy.c_str(), nullptr, 10);
    ok = errno != ERANGE;
  }
  if (!ok || v < min || v > max)
    throw Error(ErrorKind::invalid_input, fmt::format("{} must be an integer in the [{}, {}] range, but '{}' was given",
                                                      what, min, max, std::string(raw.substr(0, 64))));
  return v;
}

SENS_END_NAMESPACE
