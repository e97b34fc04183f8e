// Task files: the shipped knot-tying task loads and round-trips; malformed files give errors that
// name the line and the item.
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "fulcrum/task/task_file.hpp"

namespace fulcrum::task {
namespace {

const char* kGood = R"({
  "format": "fulcrum-task",
  "version": 1,
  "name": "tiny",
  "pre": { "a.ready": true },
  "post": { "b.done": true },
  "tasklets": [
    { "name": "first", "kind": "linear", "track": "left", "duration": [1, 2],
      "pre": { "a.ready": true }, "post": { "a.moved": 0.5 } },
    { "name": "second", "kind": "force", "track": "right", "duration": [0.5, "inf"],
      "post": { "b.done": true } }
  ],
  "relations": [
    "first < second"
  ]
})";

std::string errorOf(const std::string& text) {
  try {
    (void)parseTask(text, "tiny.json");
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

TEST(TaskFile, ParsesAndRoundTrips) {
  const Task t = parseTask(kGood, "tiny.json");
  ASSERT_EQ(t.tasklets.size(), 2U);
  EXPECT_EQ(t.tasklets[1].kind, TaskletKind::kForceRestricted);
  EXPECT_TRUE(std::isinf(t.tasklets[1].max_duration));
  EXPECT_EQ(std::get<double>(t.tasklets[0].post.at("a.moved")), 0.5);
  const Task back = parseTask(toJson(t), "back.json");
  EXPECT_EQ(toJson(back), toJson(t));
  const Task knot = loadTask(FULCRUM_SOURCE_DIR "/examples/knot_tying/knot_tying.task.json");
  EXPECT_EQ(knot.tasklets.size(), 10U);
  EXPECT_EQ(toJson(parseTask(toJson(knot))), toJson(knot));
}

TEST(TaskFile, UnknownTaskletNamesLineAndRelation) {
  const std::string e = errorOf(replaced(kGood, "\"first < second\"", "\"first < third\""));
  EXPECT_NE(e.find("tiny.json:14"), std::string::npos) << e;
  EXPECT_NE(e.find("relation 'first < third'"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown tasklet 'third'"), std::string::npos) << e;
}

TEST(TaskFile, UnknownRelationNamesLineAndRelation) {
  const std::string e = errorOf(replaced(kGood, "\"first < second\"", "\"first << second\""));
  EXPECT_NE(e.find("tiny.json:14:5: relation 'first << second'"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown relation '<<'"), std::string::npos) << e;
}

TEST(TaskFile, DuplicateNameNamesTheSecondOccurrence) {
  const std::string e = errorOf(replaced(kGood, "{ \"name\": \"second\"", "{ \"name\": \"first\""));
  EXPECT_NE(e.find("tiny.json:10:15: tasklet 'first'"), std::string::npos) << e;
  EXPECT_NE(e.find("duplicate"), std::string::npos) << e;
}

TEST(TaskFile, BadNumberNamesLineAndTasklet) {
  std::string e = errorOf(replaced(kGood, "\"duration\": [1, 2]", "\"duration\": [1, \"two\"]"));
  EXPECT_NE(e.find("tiny.json:8:15: tasklet 'first'"), std::string::npos) << e;
  e = errorOf(replaced(kGood, "\"duration\": [1, 2]", "\"duration\": [3, 2]"));
  EXPECT_NE(e.find("tiny.json:8:15: tasklet 'first'"), std::string::npos) << e;
  e = errorOf(replaced(kGood, "\"kind\": \"linear\"", "\"kind\": \"spiral\""));
  EXPECT_NE(e.find("unknown kind 'spiral'"), std::string::npos) << e;
}

TEST(TaskFile, SyntaxAndFormatErrors) {
  std::string e = errorOf(replaced(kGood, "\"version\": 1,", "\"version\": 1"));
  EXPECT_NE(e.find("tiny.json:4"), std::string::npos) << e;
  EXPECT_NE(e.find("JSON syntax error"), std::string::npos) << e;
  e = errorOf(replaced(kGood, "\"version\": 1", "\"version\": 7"));
  EXPECT_NE(e.find("tiny.json:3"), std::string::npos) << e;
  EXPECT_THROW((void)loadTask("/nonexistent.task.json"), InvalidInput);
}

TEST(TaskFile, WrongTypesAndHostileNumbersAreInvalidInput) {
  // Finding 23.1: type_error.302 and out_of_range.406 escaped; 23.8: the version wrapped around.
  const std::pair<const char*, const char*> cases[] = {
      {"\"format\": \"fulcrum-task\"", "\"format\": 7"},
      {"\"name\": \"tiny\"", "\"name\": [1]"},
      {"\"kind\": \"linear\"", "\"kind\": 3"},
      {"\"track\": \"left\"", "\"track\": [\"left\"]"},
      {"\"duration\": [1, 2]", "\"duration\": [1, 2],\n \"reference\": 5"},
      {"\"duration\": [1, 2]", "\"duration\": [1e400, 2]"},
      {"\"version\": 1", "\"version\": 4294967297"},
      {"\"version\": 1", "\"version\": 1.0"},
      {"\"first < second\"", "7"},
      {"\"a.moved\": 0.5", "\"a.moved\": [0.5]"},
      {"\"name\": \"first\"", "\"name\": \"\""},
  };
  for (const auto& [from, to] : cases) {
    const std::string e = errorOf(replaced(kGood, from, to));
    EXPECT_NE(e.find("tiny.json:"), std::string::npos) << to << " -> " << e;
  }
}

TEST(TaskFile, LongNamesAreCutInMessages) {
  const std::string e = errorOf(replaced(kGood, "\"first < second\"", "\"first < " + std::string(100000, 'x') + "\""));
  EXPECT_NE(e.find("unknown tasklet 'xxxxxxxx"), std::string::npos) << e.substr(0, 200);
  EXPECT_LT(e.size(), 300U);
}

TEST(TaskFile, DeepNestingIsRefused) {
  // Finding 23.2: a 200 KB task file nested 100k deep overflowed the stack.
  const std::string deep = replaced(kGood, "\"a.ready\": true }", "\"a.ready\": " +
                                    std::string(100000, '[') + std::string(100000, ']') + " }");
  const std::string e = errorOf(deep);
  EXPECT_NE(e.find("nested deeper than"), std::string::npos) << e.substr(0, 200);
}

TEST(TaskFile, ManyTaskletsParseInLinearTime) {
  // Finding 23.5: a line lookup and a linear find per tasklet made 20,000 tasklets take 35 s.
  std::string text = R"({"format": "fulcrum-task", "version": 1, "tasklets": [)";
  for (int i = 0; i < 20000; ++i) {
    text += (i ? ",\n" : "\n") + std::string("{\"name\": \"t") + std::to_string(i) +
            "\", \"kind\": \"linear\", \"track\": \"left\", \"duration\": [1, 2]}";
  }
  text += "], \"relations\": [";
  for (int i = 1; i < 20000; ++i) text += (i > 1 ? ", \"t" : "\"t") + std::to_string(i - 1) + " < t" + std::to_string(i) + "\"";
  text += "]}";
  const Task t = parseTask(text, "many.json");
  EXPECT_EQ(t.tasklets.size(), 20000U);
  EXPECT_EQ(t.relations.size(), 19999U);
  EXPECT_EQ(t.relations.back().b, 19999);
}

}  // namespace
}  // namespace fulcrum::task
