// The JSON layer of the file readers: positions of values, and every hostile document refused with
// an InvalidInput naming file:line:column (never a nlohmann exception, a stack overflow or a
// quadratic blow-up).
#include <string>

#include <gtest/gtest.h>

#include "fulcrum/io/json.hpp"

namespace fulcrum::io {
namespace {

std::string errorOf(const std::string& text) {
  try {
    const JsonDocument doc(text, "f.json");
  } catch (const InvalidInput& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("FOREIGN EXCEPTION: ") + e.what();
  }
  return "";
}

TEST(JsonDocument, PositionsOfEveryValue) {
  const std::string text = "{\n  \"a\": [1, {\"b\": \"x\"}],\n  \"c\":\ttrue,\n  \"d\": {}\n}";
  const JsonDocument doc(text, "f.json");
  const Json& r = doc.root();
  EXPECT_EQ(doc.where(r), "f.json:1:1");
  EXPECT_EQ(doc.where(r["a"]), "f.json:2:8");
  EXPECT_EQ(doc.where(r["a"][0]), "f.json:2:9");
  EXPECT_EQ(doc.where(r["a"][1]), "f.json:2:12");
  EXPECT_EQ(doc.where(r["a"][1]["b"]), "f.json:2:18");
  EXPECT_EQ(doc.where(r["c"]), "f.json:3:8");
  EXPECT_EQ(doc.where(r["d"]), "f.json:4:8");
  const Json other = 1;
  EXPECT_EQ(doc.where(other), "f.json");  // not of this document
}

TEST(JsonDocument, EscapedQuotesAndEmptyContainers) {
  const std::string text = R"({"k\"ey": "v\\", "e": [], "o": {}, "z": [[], {}, "\"]"]})";
  const JsonDocument doc(text, "f.json");
  EXPECT_EQ(doc.where(doc.root()["z"][2]), "f.json:1:50");
  EXPECT_EQ(doc.root()["k\"ey"], "v\\");
}

TEST(JsonDocument, SyntaxErrorsNameLineAndColumn) {
  const std::string e = errorOf("{\n  \"a\": 1,\n  \"b\" 2\n}");
  EXPECT_NE(e.find("f.json:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("JSON syntax error"), std::string::npos) << e;
  EXPECT_NE(errorOf("").find("f.json:1:1"), std::string::npos) << errorOf("");
  EXPECT_NE(errorOf("{\"a\": \"\xff\"}").find("syntax"), std::string::npos);  // invalid UTF-8
}

TEST(JsonDocument, OverflowingNumbersAreRefusedWithTheirPosition) {
  // Finding 23.1: nlohmann's out_of_range.406 escaped the readers.
  std::string e = errorOf("[1e400]");
  EXPECT_NE(e.find("f.json:1:2: number out of range '1e400'"), std::string::npos) << e;
  e = errorOf("[-" + std::string(400, '9') + "]");
  EXPECT_NE(e.find("number out of range"), std::string::npos) << e;
  EXPECT_LT(e.size(), 200U) << "the number is cut to an excerpt";
  EXPECT_EQ(errorOf("[1e-400, 1.5e+300, -0.0]"), "");  // underflow is 0, not an error
}

TEST(JsonDocument, DeepNestingIsRefusedBeforeParsing) {
  // Finding 23.2: 100k-deep documents overflowed the stack in the readers' deep copies.
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string e = errorOf(deep);
  EXPECT_NE(e.find("f.json:1:65: nested deeper than 64 levels"), std::string::npos) << e;
  const std::string ok = std::string(64, '[') + std::string(64, ']');
  EXPECT_EQ(errorOf(ok), "");
  // Brackets inside strings do not count.
  EXPECT_EQ(errorOf("[\"" + std::string(1000, '[') + "\"]"), "");
}

TEST(JsonDocument, DuplicateKeysAreRefused) {
  std::string e = errorOf("{\"a\": 1,\n \"a\": 2}");
  EXPECT_NE(e.find("f.json:2:2: duplicate key 'a'"), std::string::npos) << e;
  e = errorOf(R"({"a": 1, "\u0061": 2})");  // the same key written differently
  EXPECT_NE(e.find("duplicate key"), std::string::npos) << e;
  EXPECT_EQ(errorOf(R"({"a": {"a": 1}, "b": [{"a": 1}, {"a": 2}]})"), "");
}

TEST(JsonDocument, TypedAccessorsNameTheItem) {
  const JsonDocument doc("{\n \"n\": 4294967297,\n \"s\": 3,\n \"x\": 1e300,\n \"big\": 18446744073709551615\n}",
                         "f.json");
  const Json& r = doc.root();
  try {
    (void)doc.integer(r["n"], "n", 1, 1);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("f.json:2:7: n: must be in [1, 1]"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)doc.integer(r["big"], "big", 0, 10), InvalidInput);
  EXPECT_EQ(doc.integer(r["n"], "n", 0, 1LL << 40), 4294967297LL);
  EXPECT_THROW((void)doc.string(r["s"], "s"), InvalidInput);
  try {
    (void)doc.number(r["x"], "x", 0.0, 1e3);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("x: must be in [0, 1000]"), std::string::npos) << e.what();
  }
  try {
    (void)doc.at(r, "missing", "top");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("f.json:1:1: top.missing: missing"), std::string::npos) << e.what();
  }
  EXPECT_EQ(JsonDocument::find(r["s"], "k"), nullptr);
}

TEST(JsonDocument, ExcerptsAreShortAndPrintable) {
  EXPECT_EQ(excerpt("abc"), "abc");
  EXPECT_EQ(excerpt(std::string(100, 'x')), std::string(40, 'x') + "...");
  EXPECT_EQ(excerpt("a\nb\x01\xc3\xa9"), "a?b???");
}

TEST(JsonDocument, LargeFlatDocumentsAreLinear) {
  // 200k values: one pass each for depth, parse, positions.
  std::string text = "[";
  for (int i = 0; i < 200000; ++i) text += (i ? ",{\"k\":" : "{\"k\":") + std::to_string(i) + "}";
  text += "]";
  const JsonDocument doc(text, "f.json");
  EXPECT_EQ(doc.root().size(), 200000U);
  EXPECT_EQ(doc.where(doc.root()[199999]["k"]).substr(0, 9), "f.json:1:");
}

}  // namespace
}  // namespace fulcrum::io
