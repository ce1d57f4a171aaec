// Bounds and escapes of untrusted text (common/core/text.hpp).
#include "common/core/text.hpp"

#include <gtest/gtest.h>

namespace terramesh {
namespace {

TEST(CheckText, AcceptsPrintableAsciiAndUtf8WithinTheLimit) {
  EXPECT_TRUE(CheckText("by", "alice", kNameLimit).ok());
  EXPECT_TRUE(CheckText("by", "Zoë Ångström", kNameLimit).ok());
  EXPECT_TRUE(CheckText("by", std::string(64, 'a'), kNameLimit).ok());
  EXPECT_TRUE(CheckText("reason", "line one\nline two", kReasonLimit).ok());
  EXPECT_TRUE(CheckText("request_id", "", kRequestIdLimit).ok());
}

TEST(CheckText, RefusesLengthControlCharactersAndBadUtf8NamingTheField) {
  auto too_long = CheckText("by", std::string(65, 'a'), kNameLimit);
  ASSERT_FALSE(too_long.ok());
  EXPECT_EQ(too_long.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(too_long.error().message.find("by: 65 bytes (at most 64)"), std::string::npos)
      << too_long.error().message;

  auto empty = CheckText("holder", "", kNameLimit);
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().message, "holder: empty");

  auto escape = CheckText("reason", "ok\x1b[2Jforged", kReasonLimit);
  ASSERT_FALSE(escape.ok());
  EXPECT_NE(escape.error().message.find("control character 0x1b at byte 2"), std::string::npos)
      << escape.error().message;
  // The message itself carries no raw control character.
  EXPECT_EQ(escape.error().message.find('\x1b'), std::string::npos);

  EXPECT_FALSE(CheckText("by", "a\nb", kNameLimit).ok());          // no newline in a name
  EXPECT_FALSE(CheckText("by", "a\x7f", kNameLimit).ok());         // DEL
  EXPECT_FALSE(CheckText("by", "a\xc2\x9b", kNameLimit).ok());     // C1 CSI as UTF-8
  EXPECT_FALSE(CheckText("by", "\xff", kNameLimit).ok());          // not UTF-8
  EXPECT_FALSE(CheckText("by", "\xc0\xaf", kNameLimit).ok());      // overlong '/'
  EXPECT_FALSE(CheckText("by", "\xed\xa0\x80", kNameLimit).ok());  // a surrogate
  EXPECT_FALSE(CheckText("by", "\xe2\x82", kNameLimit).ok());      // truncated sequence
}

TEST(Quote, CutsLongValuesToTheLimitAndSaysTheirSize) {
  const std::string big(1 << 20, 'x');
  const std::string q = Quote(big);
  EXPECT_EQ(q, "'" + std::string(kQuoteBytes, 'x') + "'... (1048576 bytes)");
  EXPECT_EQ(Quote("short"), "'short'");
  // A cut never splits a UTF-8 character: 79 ASCII bytes then a 2-byte character.
  const std::string mixed = std::string(79, 'a') + "\xc3\xa9" + "tail";
  const std::string qm = Quote(mixed);
  EXPECT_EQ(qm, "'" + std::string(79, 'a') + "'... (85 bytes)");
  EXPECT_TRUE(CheckText("q", qm, {200, true, false}).ok()) << qm;
}

TEST(EscapeControl, WritesEveryControlCharacterAsAnEscapeAndKeepsTheRest) {
  EXPECT_EQ(EscapeControl("plain"), "plain");
  EXPECT_EQ(EscapeControl("Zoë"), "Zoë");
  EXPECT_EQ(EscapeControl("a\nb\tc\rd"), "a\\nb\\tc\\rd");
  EXPECT_EQ(EscapeControl("\x1b[2J"), "\\x1b[2J");
  EXPECT_EQ(EscapeControl(std::string("\0z", 2)), "\\x00z");
  EXPECT_EQ(EscapeControl("\x7f"), "\\x7f");
  EXPECT_EQ(EscapeControl("\xc2\x9b"), "\\x9b");  // C1 CSI
  EXPECT_EQ(EscapeControl("\xff"), "\\xff");      // a stray byte
  // Whatever the input, the output has no byte below 0x20 and no DEL.
  std::string all;
  for (int c = 0; c < 256; ++c) all.push_back(static_cast<char>(c));
  for (char c : EscapeControl(all)) {
    EXPECT_GE(static_cast<unsigned char>(c), 0x20);
    EXPECT_NE(c, '\x7f');
  }
}

}  // namespace
}  // namespace terramesh
