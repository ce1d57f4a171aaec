#include "common/core/text.hpp"

#include <cstdint>
#include <cstdio>

namespace terramesh {
namespace {

// The length of the UTF-8 sequence starting at s[i] (1-4), or 0 when it is not valid UTF-8
// (overlong forms, surrogates and code points above U+10FFFF are invalid, RFC 3629).
size_t Utf8Length(std::string_view s, size_t i, uint32_t* code_point) {
  const auto b = [&](size_t k) { return static_cast<uint8_t>(s[i + k]); };
  const uint8_t c = b(0);
  if (c < 0x80) {
    *code_point = c;
    return 1;
  }
  size_t n = 0;
  uint32_t cp = 0;
  if ((c & 0xE0) == 0xC0) {
    n = 2;
    cp = c & 0x1Fu;
  } else if ((c & 0xF0) == 0xE0) {
    n = 3;
    cp = c & 0x0Fu;
  } else if ((c & 0xF8) == 0xF0) {
    n = 4;
    cp = c & 0x07u;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((b(k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b(k) & 0x3Fu);
  }
  static constexpr uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  *code_point = cp;
  return n;
}

bool IsControl(uint32_t cp) { return cp < 0x20 || cp == 0x7F || (cp >= 0x80 && cp < 0xA0); }

void AppendEscape(uint32_t cp, std::string& out) {
  switch (cp) {
    case '\n':
      out += "\\n";
      return;
    case '\r':
      out += "\\r";
      return;
    case '\t':
      out += "\\t";
      return;
    default: {
      char buf[12];
      std::snprintf(buf, sizeof buf, cp < 0x100 ? "\\x%02x" : "\\u%04x", static_cast<unsigned>(cp));
      out += buf;
    }
  }
}

}  // namespace

Status CheckText(std::string_view field, std::string_view value, const TextLimit& limit) {
  const std::string name(field);
  if (value.size() > limit.max_bytes) {
    return InvalidArgument(name + ": " + std::to_string(value.size()) + " bytes (at most " +
                           std::to_string(limit.max_bytes) + "): " + Quote(value));
  }
  if (value.empty() && !limit.allow_empty) return InvalidArgument(name + ": empty");
  for (size_t i = 0; i < value.size();) {
    uint32_t cp = 0;
    const size_t n = Utf8Length(value, i, &cp);
    if (n == 0) {
      return InvalidArgument(name + ": not valid UTF-8 at byte " + std::to_string(i) + ": " +
                             Quote(value));
    }
    if (IsControl(cp) && !(cp == '\n' && limit.allow_newline)) {
      char code[12];
      std::snprintf(code, sizeof code, "0x%02x", static_cast<unsigned>(cp));
      return InvalidArgument(name + ": control character " + code + " at byte " +
                             std::to_string(i) + ": " + Quote(value));
    }
    i += n;
  }
  return Status::Ok();
}

std::string EscapeControl(std::string_view value) {
  std::string out;
  out.reserve(value.size());
  for (size_t i = 0; i < value.size();) {
    uint32_t cp = 0;
    const size_t n = Utf8Length(value, i, &cp);
    if (n == 0) {  // a stray byte: shown as its value, never passed through
      AppendEscape(static_cast<uint8_t>(value[i]), out);
      ++i;
      continue;
    }
    if (IsControl(cp)) {
      AppendEscape(cp, out);
    } else {
      out.append(value.substr(i, n));
    }
    i += n;
  }
  return out;
}

std::string Quote(std::string_view value, size_t max_bytes) {
  // Built by appending (GCC 12 warns falsely on "'" + std::string at -O2, -Wrestrict).
  std::string out(1, '\'');
  if (value.size() <= max_bytes) {
    out.append(EscapeControl(value));
    out.push_back('\'');
    return out;
  }
  // Cut on a character boundary so the quote itself stays valid UTF-8.
  size_t cut = max_bytes;
  while (cut > 0 && (static_cast<uint8_t>(value[cut]) & 0xC0) == 0x80) --cut;
  out.append(EscapeControl(value.substr(0, cut)));
  out.append("'... (");
  out.append(std::to_string(value.size()));
  out.append(" bytes)");
  return out;
}

}  // namespace terramesh
