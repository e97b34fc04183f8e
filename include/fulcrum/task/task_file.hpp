/// @file
/// Task definitions as JSON files (format "fulcrum-task", version 1): reading with errors that name
/// the line and the item, and writing.
#pragma once

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/task/task.hpp"

namespace fulcrum::task {

namespace detail {

// 1-based line of the n-th (0-based) occurrence of `needle` at or after `from`; the line of `from`
// if not found. nlohmann's DOM keeps no source positions, so items are found again in the text.
inline std::size_t lineOf(const std::string& text, const std::string& needle, std::size_t from = 0,
                          std::size_t nth = 0) {
  std::size_t pos = from;
  for (std::size_t k = 0; k <= nth; ++k) {
    const std::size_t p = text.find(needle, k == 0 ? pos : pos + 1);
    if (p == std::string::npos) break;
    pos = p;
  }
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(std::min(pos, text.size())), '\n'));
}

inline Facts facts(const nlohmann::json& j, const std::string& where) {
  Facts f;
  if (j.is_null()) return f;
  if (!j.is_object()) throw InvalidInput(where, "a condition must be an object of \"object.property\": value");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const nlohmann::json& v = it.value();
    if (v.is_boolean()) {
      f[it.key()] = v.get<bool>();
    } else if (v.is_number()) {
      f[it.key()] = v.get<double>();
    } else if (v.is_string()) {
      f[it.key()] = v.get<std::string>();
    } else {
      throw InvalidInput(where + " '" + it.key() + "'", "a value must be a boolean, a number or a string");
    }
  }
  return f;
}

inline nlohmann::json toJson(const Facts& f) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : f) {
    std::visit([&](const auto& x) { j[k] = x; }, v);
  }
  return j;
}

}  // namespace detail

/// Reads a task definition from JSON text. Format (docs/task.md):
/// ```
/// { "format": "fulcrum-task", "version": 1, "name": "...",
///   "pre": {"needle.state": "pierced"}, "post": {"knot.state": "tied"},
///   "tasklets": [ {"name": "pull", "kind": "2d", "track": "left", "duration": [2, 6],
///                  "pre": {...}, "post": {...}, "reference": "..."} ],
///   "relations": ["pull < wind", "wind = follow", "a != b"] }
/// ```
/// @param text the document
/// @param source a name for messages (the file name)
/// @throws InvalidInput whose message starts with "source:line:" and names the tasklet or relation
///         (unknown tasklet, unknown relation, duplicate name, bad number, bad kind); nothing is
///         returned half-built
inline Task parseTask(const std::string& text, const std::string& source = "<string>") {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const std::size_t byte = e.byte == 0 ? 0 : e.byte - 1;
    throw InvalidInput(source + ":" + std::to_string(detail::lineOf(text, "", byte)), std::string("JSON syntax error: ") + e.what());
  }
  auto at = [&](std::size_t line) { return source + ":" + std::to_string(line); };
  if (!doc.is_object() || doc.value("format", std::string()) != "fulcrum-task") {
    throw InvalidInput(at(1), "expected \"format\": \"fulcrum-task\"");
  }
  if (!doc.contains("version") || !doc["version"].is_number_integer() || doc["version"].get<int>() != 1) {
    throw InvalidInput(at(detail::lineOf(text, "\"version\"")), "expected \"version\": 1");
  }
  Task task;
  task.name = doc.value("name", std::string("task"));
  task.pre = detail::facts(doc.value("pre", nlohmann::json()), at(detail::lineOf(text, "\"pre\"")) + ": task pre");
  task.post = detail::facts(doc.value("post", nlohmann::json()), at(detail::lineOf(text, "\"post\"")) + ": task post");
  const std::size_t tasklets_at = text.find("\"tasklets\"");
  if (!doc.contains("tasklets") || !doc["tasklets"].is_array()) {
    throw InvalidInput(at(1), "expected a \"tasklets\" array");
  }
  for (const nlohmann::json& jt : doc["tasklets"]) {
    if (!jt.is_object() || !jt.contains("name") || !jt["name"].is_string()) {
      throw InvalidInput(at(detail::lineOf(text, "{", tasklets_at, task.tasklets.size())), "a tasklet needs a \"name\"");
    }
    Tasklet t;
    t.name = jt["name"].get<std::string>();
    const std::string quoted = "\"" + t.name + "\"";
    const std::size_t line = detail::lineOf(text, quoted, tasklets_at);
    const std::string item = at(line) + ": tasklet '" + t.name + "'";
    if (task.find(t.name) >= 0) {
      throw InvalidInput(at(detail::lineOf(text, quoted, tasklets_at, 1)) + ": tasklet '" + t.name + "'", "duplicate tasklet name");
    }
    const std::string kind = jt.value("kind", std::string());
    if (kind == "linear") {
      t.kind = TaskletKind::kLinear;
    } else if (kind == "2d") {
      t.kind = TaskletKind::kPlanar;
    } else if (kind == "force") {
      t.kind = TaskletKind::kForceRestricted;
    } else if (kind == "sync") {
      t.kind = TaskletKind::kSynchronized;
    } else {
      throw InvalidInput(item, "unknown kind '" + kind + "' (linear, 2d, force, sync)");
    }
    t.track = jt.value("track", std::string());
    if (t.track.empty()) throw InvalidInput(item, "needs a \"track\"");
    const nlohmann::json d = jt.value("duration", nlohmann::json());
    if (!d.is_array() || d.size() != 2 || !d[0].is_number() ||
        !(d[1].is_number() || (d[1].is_string() && d[1].get<std::string>() == "inf"))) {
      throw InvalidInput(item, "\"duration\" must be [min, max] in seconds (max may be \"inf\")");
    }
    t.min_duration = d[0].get<double>();
    t.max_duration = d[1].is_number() ? d[1].get<double>() : std::numeric_limits<double>::infinity();
    if (!(t.min_duration > 0) || !(t.max_duration >= t.min_duration)) {
      throw InvalidInput(item, "bad duration: need 0 < min <= max");
    }
    t.pre = detail::facts(jt.value("pre", nlohmann::json()), item + " pre");
    t.post = detail::facts(jt.value("post", nlohmann::json()), item + " post");
    t.reference = jt.value("reference", std::string());
    if (t.kind == TaskletKind::kSynchronized && t.reference.empty()) {
      throw InvalidInput(item, "a sync tasklet needs a \"reference\"");
    }
    task.tasklets.push_back(t);
  }
  const std::size_t relations_at = text.find("\"relations\"");
  if (doc.contains("relations")) {
    if (!doc["relations"].is_array()) throw InvalidInput(at(detail::lineOf(text, "\"relations\"")), "expected an array");
    for (const nlohmann::json& jr : doc["relations"]) {
      const std::string s = jr.is_string() ? jr.get<std::string>() : jr.dump();
      const std::string item = at(detail::lineOf(text, s, relations_at)) + ": relation '" + s + "'";
      std::istringstream in(s);
      std::string a, op, b, rest;
      in >> a >> op >> b;
      if (!jr.is_string() || a.empty() || b.empty() || (in >> rest)) {
        throw InvalidInput(item, "expected \"<tasklet> <op> <tasklet>\" with op one of <, =, !=");
      }
      RelationType type;
      if (op == "<") {
        type = RelationType::kPrecedes;
      } else if (op == "=") {
        type = RelationType::kSynchronous;
      } else if (op == "!=" || op == "\u2260") {
        type = RelationType::kExcludes;
      } else {
        throw InvalidInput(item, "unknown relation '" + op + "' (<, =, !=)");
      }
      for (const std::string* n : {&a, &b}) {
        if (task.find(*n) < 0) throw InvalidInput(item, "unknown tasklet '" + *n + "'");
      }
      task.relate(a, type, b);
    }
  }
  return task;
}

/// Reads a task definition file. @throws InvalidInput (unreadable, or see `parseTask`)
inline Task loadTask(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInput(path, "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseTask(ss.str(), path);
}

/// Writes a task as JSON text that `parseTask` reads back.
inline std::string toJson(const Task& task) {
  nlohmann::json tasklets = nlohmann::json::array();
  for (const Tasklet& t : task.tasklets) {
    nlohmann::json j = {{"name", t.name}, {"kind", toString(t.kind)}, {"track", t.track},
                        {"pre", detail::toJson(t.pre)}, {"post", detail::toJson(t.post)}};
    j["duration"] = std::isinf(t.max_duration) ? nlohmann::json{t.min_duration, "inf"}
                                               : nlohmann::json{t.min_duration, t.max_duration};
    if (!t.reference.empty()) j["reference"] = t.reference;
    tasklets.push_back(j);
  }
  nlohmann::json relations = nlohmann::json::array();
  for (const Relation& r : task.relations) relations.push_back(task.describe(r));
  return nlohmann::json{{"format", "fulcrum-task"}, {"version", 1}, {"name", task.name},
                        {"pre", detail::toJson(task.pre)}, {"post", detail::toJson(task.post)},
                        {"tasklets", tasklets}, {"relations", relations}}
             .dump(2) + "\n";
}

}  // namespace fulcrum::task
