// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <string>

#include "chimera/io/api_request.hpp"

using namespace chimera;
using io::parse_api_request;

namespace {

std::string error_of(const std::string& body) {
  auto r = parse_api_request(body);
  EXPECT_FALSE(r.ok()) << body << " was accepted";
  if (r.ok()) return "";
  EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
  return r.error().message;
}

bool mentions(const std::string& msg, const std::string& word) { return msg.find(word) != std::string::npos; }

}  // namespace

TEST(ApiRequest, ReadsAMergeRequest) {
  auto r = parse_api_request(R"({"op":"merge","entry":"man","donor":"fox","part":"head","at_joint":"neck","scale":1.5})");
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->op, "merge");
  EXPECT_EQ(r->entry, "man");
  EXPECT_EQ(r->donor, "fox");
  EXPECT_EQ(r->part, "head");
  EXPECT_EQ(r->at_joint, "neck");
  EXPECT_DOUBLE_EQ(r->scale, 1.5);
}

TEST(ApiRequest, ReadsAnEvolveRequestWithDefaults) {
  auto r = parse_api_request(R"({"op":"evolve","entry":"man","picks":[2,0],"seed":18446744073709551615})");
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->suggestions, 12);
  EXPECT_EQ(r->picks, (std::vector<int>{2, 0}));
  EXPECT_EQ(r->seed, 18446744073709551615ull);
}

TEST(ApiRequest, RefusesMalformedJsonAndWrongShapes) {
  EXPECT_TRUE(mentions(error_of("{\"op\":"), "JSON"));
  EXPECT_TRUE(mentions(error_of("[1,2]"), "object"));
  EXPECT_TRUE(mentions(error_of(R"({"entry":"man"})"), "op"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"dance","entry":"man"})"), "dance"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"inspect"})"), "entry"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"inspect","entry":7})"), "string"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"inspect","entry":"man","scael":2})"), "scael"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"merge","entry":"man","donor":"fox"})"), "part"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"merge","entry":"man","donor":"fox","part":"elbow"})"), "elbow"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"animate","entry":"man"})"), "clip"));
}

TEST(ApiRequest, RefusesNamesThatLeaveTheRepository) {
  // The last is the name x\y, escaped for JSON and C++.
  for (const char* name : {"../etc/passwd", "/abs", ".hidden", "a/b", "", "a b", "x\\\\y"})
    EXPECT_TRUE(mentions(error_of(std::string(R"({"op":"inspect","entry":")") + name + "\"}"), "entry")) << name;
  EXPECT_TRUE(mentions(error_of(R"({"op":"merge","entry":"man","donor":"..","part":"head"})"), "donor"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"inspect","entry":")" + std::string(200, 'a') + "\"}"), "longer"));
}

TEST(ApiRequest, RefusesOutOfRangeNumbers) {
  EXPECT_TRUE(mentions(error_of(R"({"op":"merge","entry":"a","donor":"b","part":"head","scale":0})"), "scale"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"merge","entry":"a","donor":"b","part":"head","scale":1e400})"), "JSON"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"evolve","entry":"a","suggestions":100000})"), "suggestions"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"evolve","entry":"a","suggestions":-1})"), "suggestions"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"evolve","entry":"a","suggestions":18446744073709551615})"), "suggestions"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"evolve","entry":"a","picks":[12]})"), "picks"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"evolve","entry":"a","picks":[1,1]})"), "twice"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"evolve","entry":"a","picks":[18446744073709551615]})"), "picks"));
  EXPECT_TRUE(mentions(error_of(R"({"op":"evolve","entry":"a","seed":-3})"), "seed"));
}

TEST(ApiRequest, RefusesHugeAndDeepBodiesBeforeParsing) {
  EXPECT_TRUE(mentions(error_of(std::string(100000, ' ') + "{}"), "limit"));
  EXPECT_TRUE(mentions(error_of(std::string(5000, '[') + std::string(5000, ']')), "deeper"));
  // Brackets inside strings are text, not nesting.
  auto r = parse_api_request(R"({"op":"animate","entry":"a","clip":"[[[[[[[[[[{{{{{{"})");
  ASSERT_TRUE(r.ok()) << r.error().what();
  EXPECT_EQ(r->clip, "[[[[[[[[[[{{{{{{");
}
