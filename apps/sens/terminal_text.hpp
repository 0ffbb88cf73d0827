// sens CLI: text from plugins (names, descriptions, messages) made safe to print on a terminal.
#pragma once

#include <string>
#include <string_view>

namespace sens::cli {

// `text` with every byte that could move the cursor, change colours or break a line escaped:
// control characters as \n, \r, \t or \xNN, C1 controls and bytes that are not valid UTF-8 as
// \xNN; valid UTF-8 (km³/s²) and everything else printable stays as it is.
[[nodiscard]] std::string printable(std::string_view text);

}  // namespace sens::cli
