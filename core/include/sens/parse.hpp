// sens: numbers read from text, one rule for every place that reads them (the command line, the
// batch and covariance files, backend options, IPOPT options):
//
//   real     an optional sign, decimal digits with an optional point and an optional decimal
//            exponent ("1", "-2.5", ".5", "3e-7"), surrounding blanks ignored; no hexadecimal, no
//            "inf" or "nan", nothing after the number, not empty. A value that overflows is
//            refused, and so is a nonzero literal that underflows to zero or to a subnormal
//            double ("1e-400", "1e-310"): a number is read in full or not at all.
//   integer  an optional sign and decimal digits, surrounding blanks ignored, within the range
//            the caller gives.
//
// Errors are Error(invalid_input) messages that begin with `what` (the flag, the option, the file
// and cell) and quote the text.
#pragma once

#include <sens/config.hpp>
#include <string>
#include <string_view>

SENS_BEGIN_NAMESPACE

[[nodiscard]] double parse_real(std::string_view text, std::string_view what);
[[nodiscard]] long parse_integer(std::string_view text, std::string_view what, long min, long max);

SENS_END_NAMESPACE
