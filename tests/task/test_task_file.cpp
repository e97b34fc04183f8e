// Task files: the shipped knot-tying task loads and round-trips; malformed files give errors that
// name the line and the item.
#include <string>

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
  EXPECT_NE(e.find("tiny.json:14: relation 'first << second'"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown relation '<<'"), std::string::npos) << e;
}

TEST(TaskFile, DuplicateNameNamesTheSecondOccurrence) {
  const std::string e = errorOf(replaced(kGood, "{ \"name\": \"second\"", "{ \"name\": \"first\""));
  EXPECT_NE(e.find("tiny.json:10: tasklet 'first'"), std::string::npos) << e;
  EXPECT_NE(e.find("duplicate"), std::string::npos) << e;
}

TEST(TaskFile, BadNumberNamesLineAndTasklet) {
  std::string e = errorOf(replaced(kGood, "\"duration\": [1, 2]", "\"duration\": [1, \"two\"]"));
  EXPECT_NE(e.find("tiny.json:8: tasklet 'first'"), std::string::npos) << e;
  e = errorOf(replaced(kGood, "\"duration\": [1, 2]", "\"duration\": [3, 2]"));
  EXPECT_NE(e.find("tiny.json:8: tasklet 'first'"), std::string::npos) << e;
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

}  // namespace
}  // namespace fulcrum::task
