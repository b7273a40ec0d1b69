// SPDX-License-Identifier: GPL-3.0-or-later
// io::parse_json_body, the parser in front of every JSON route of the studio: the size and depth
// limits hold at their boundary, the depth is that of the text (strings do not count), and what it
// accepts is exactly one JSON object. The routes' own checks are tested against the running server
// (tests/studio/test_studio_limits.cpp).
#include <gtest/gtest.h>

#include <string>

#include "chimera/io/json_body.hpp"

using namespace chimera;
using io::parse_json_body;

namespace {

std::string error_of(const std::string& body, const io::JsonBodyLimits& lim = {}) {
  auto r = parse_json_body(body, lim);
  EXPECT_FALSE(r.ok()) << body.substr(0, 80) << " was accepted";
  if (r.ok()) return "";
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
  EXPECT_EQ(r.error().message.rfind("bad JSON: ", 0), 0u) << r.error().message;
  EXPECT_EQ(r.error().message.find('\n'), std::string::npos);
  return r.error().message;
}

// Depth of a parsed value, counted on the tree: independent of the text scanner under test.
int tree_depth(const nlohmann::json& j) {
  if (!j.is_structured()) return 0;
  int d = 0;
  for (const auto& v : j) d = std::max(d, tree_depth(v));
  return d + 1;
}

std::string nested(int depth) {  // {"a":[[...[1]...]]}: `depth` levels in all
  return "{\"a\":" + std::string(depth - 1, '[') + "1" + std::string(depth - 1, ']') + "}";
}

}  // namespace

TEST(JsonBody, ReadsAnObjectAsNlohmannDoes) {
  const std::string body = R"({"name": "Fox", "pins": {"neck": [[0, 1.5, 2]]}, "s": "[[[{{{"})";
  auto r = parse_json_body(body);
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(*r, nlohmann::json::parse(body));
  EXPECT_EQ(io::json_nesting_depth(body), 4);  // brackets inside the string do not count
  EXPECT_EQ(tree_depth(*r), 4);
}

TEST(JsonBody, DepthLimitHoldsAtItsBoundary) {
  io::JsonBodyLimits lim;
  auto ok = parse_json_body(nested(lim.max_depth), lim);
  ASSERT_TRUE(ok.ok()) << ok.error().what();
  EXPECT_EQ(tree_depth(*ok), lim.max_depth);
  EXPECT_NE(error_of(nested(lim.max_depth + 1), lim).find("deeper than 16"), std::string::npos);
  EXPECT_NE(error_of(nested(200), lim).find("deeper"), std::string::npos);
  // A megabyte of '[' is refused by the depth scan (the size limit lifted to show it).
  lim.max_bytes = 2u << 20;
  EXPECT_NE(error_of(std::string(1u << 20, '['), lim).find("deeper"), std::string::npos);
  // Escaped quotes do not end a string early.
  EXPECT_EQ(io::json_nesting_depth(R"({"a":"\"[[[[[[[[[[[[[[[[[[[[\""})"), 1);
}

TEST(JsonBody, SizeLimitHoldsAtItsBoundary) {
  io::JsonBodyLimits lim;
  const std::string head = "{\"pad\":\"", tail = "\"}";
  const std::string at = head + std::string(lim.max_bytes - head.size() - tail.size(), 'x') + tail;
  ASSERT_EQ(at.size(), lim.max_bytes);
  EXPECT_TRUE(parse_json_body(at, lim).ok());
  const std::string over = head + std::string(lim.max_bytes - head.size() - tail.size() + 1, 'x') + tail;
  EXPECT_NE(error_of(over, lim).find("65537 bytes exceeds the limit of 65536"), std::string::npos);
}

TEST(JsonBody, RefusesWhatIsNotOneObject) {
  for (const char* b : {"", "{", "{not json", "[1, 2", "{\"a\":1} trailing", "{\"a\":1}{}", "\xff\xfe{}",
                        "{\"a\": \"\xc3\x28\"}"})
    EXPECT_NE(error_of(b).find("not JSON"), std::string::npos) << b;
  for (const char* b : {"[]", "1", "\"x\"", "null", "true"})
    EXPECT_NE(error_of(b).find("must be a JSON object"), std::string::npos) << b;
}
