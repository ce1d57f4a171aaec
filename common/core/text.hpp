// Bounds on text that crosses a trust boundary (docs/api.md, "Bounds"): request ids, names and
// reasons are checked on input (length, no control characters, valid UTF-8), quoted in error
// messages at most kQuoteBytes long, and escaped when printed to a terminal or a log.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "common/core/error.hpp"

namespace terramesh {

struct TextLimit {
  size_t max_bytes = 0;
  bool allow_empty = true;
  bool allow_newline =
      false;  // '\n' (a multi-line reason); every other control character is refused
};

inline constexpr size_t kQuoteBytes = 80;
inline constexpr TextLimit kRequestIdLimit{128, true, false};
inline constexpr TextLimit kNameLimit{64, false, false};
inline constexpr TextLimit kReasonLimit{1024, true, true};

// OK, or InvalidArgument naming `field` and what is wrong: "reason: 4194304 bytes (at most
// 1024)", "by: control character 0x1b at byte 3", "request_id: not valid UTF-8 at byte 7".
Status CheckText(std::string_view field, std::string_view value, const TextLimit& limit);

// The value for an error message: control characters escaped (\n, \x1b, ...), cut to at most
// max_bytes of the original with "... (N bytes)" appended when longer.
std::string Quote(std::string_view value, size_t max_bytes = kQuoteBytes);

// The value with every control character (C0, DEL, and the C1 range of UTF-8) written as an
// escape ("\x1b", "\n"), so that printing it cannot move the cursor, clear a screen or forge a
// line. Printable text, including UTF-8, is unchanged.
std::string EscapeControl(std::string_view value);

}  // namespace terramesh
