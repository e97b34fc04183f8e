/// @file
/// Task definitions as JSON files (format "fulcrum-task", version 1): reading with errors that name
/// the line and the item, and writing.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>

#include <nlohmann/json.hpp>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/io/json.hpp"
#include "fulcrum/task/task.hpp"

namespace fulcrum::task {

namespace detail {

inline Facts facts(const io::JsonDocument& doc, const io::Json* j, const std::string& item) {
  Facts f;
  if (j == nullptr || j->is_null()) return f;
  if (!j->is_object()) doc.fail(*j, item, "a condition must be an object of \"object.property\": value");
  for (auto it = j->begin(); it != j->end(); ++it) {
    const io::Json& v = it.value();
    if (v.is_boolean()) {
      f[it.key()] = v.get<bool>();
    } else if (v.is_number()) {
      f[it.key()] = doc.number(v, item + " '" + io::excerpt(it.key()) + "'");
    } else if (v.is_string()) {
      f[it.key()] = v.get<std::string>();
    } else {
      doc.fail(v, item + " '" + io::excerpt(it.key()) + "'", "a value must be a boolean, a number or a string");
    }
  }
  return f;
}

inline nlohmann::json toJson(const Facts& f) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& kv : f) {
    const std::string& k = kv.first;
    std::visit([&j, &k](const auto& x) { j[k] = x; }, kv.second);
  }
  return j;
}

}  // namespace detail

/// Reads a task definition from a value of a parsed JSON document (a task file's root, or the
/// `"task"` member of a knowledge base).
/// @param doc the document (for positions and messages)
/// @param root the task's object
/// @throws InvalidInput as `parseTask`
inline Task parseTask(const io::JsonDocument& doc, const io::Json& root) {
  const io::Json* format = io::JsonDocument::find(root, "format");
  if (format == nullptr || !format->is_string() || format->get<std::string>() != "fulcrum-task") {
    doc.fail(format != nullptr ? *format : root, "", "expected \"format\": \"fulcrum-task\"");
  }
  const io::Json* version = io::JsonDocument::find(root, "version");
  if (version == nullptr || !version->is_number_integer() || version->get<std::int64_t>() != 1) {
    doc.fail(version != nullptr ? *version : root, "", "expected \"version\": 1");
  }
  Task task;
  const io::Json* name = io::JsonDocument::find(root, "name");
  task.name = name != nullptr ? doc.string(*name, "task name") : std::string("task");
  task.pre = detail::facts(doc, io::JsonDocument::find(root, "pre"), "task pre");
  task.post = detail::facts(doc, io::JsonDocument::find(root, "post"), "task post");
  const io::Json* tasklets = io::JsonDocument::find(root, "tasklets");
  if (tasklets == nullptr || !tasklets->is_array()) {
    doc.fail(tasklets != nullptr ? *tasklets : root, "", "expected a \"tasklets\" array");
  }
  std::unordered_map<std::string, int> index;  // name -> tasklet (linear time in the tasklets)
  index.reserve(tasklets->size());
  for (const io::Json& jt : *tasklets) {
    const io::Json* jname = io::JsonDocument::find(jt, "name");
    if (jname == nullptr || !jname->is_string()) {
      doc.fail(jname != nullptr ? *jname : jt, "", "a tasklet needs a \"name\" string");
    }
    Tasklet t;
    t.name = jname->get<std::string>();
    const std::string item = doc.where(*jname) + ": tasklet '" + io::excerpt(t.name) + "'";
    const auto fail = [&item](const std::string& why) { throw InvalidInput(item, why); };
    if (t.name.empty()) fail("a tasklet name must not be empty");
    if (!index.emplace(t.name, static_cast<int>(task.tasklets.size())).second) fail("duplicate tasklet name");
    const io::Json* jkind = io::JsonDocument::find(jt, "kind");
    if (jkind != nullptr && !jkind->is_string()) fail("\"kind\" must be a string (linear, 2d, force, sync)");
    const std::string kind = jkind != nullptr ? jkind->get<std::string>() : std::string();
    if (kind == "linear") {
      t.kind = TaskletKind::kLinear;
    } else if (kind == "2d") {
      t.kind = TaskletKind::kPlanar;
    } else if (kind == "force") {
      t.kind = TaskletKind::kForceRestricted;
    } else if (kind == "sync") {
      t.kind = TaskletKind::kSynchronized;
    } else {
      fail("unknown kind '" + io::excerpt(kind) + "' (linear, 2d, force, sync)");
    }
    const io::Json* track = io::JsonDocument::find(jt, "track");
    if (track == nullptr || !track->is_string() || track->get<std::string>().empty()) {
      fail("needs a \"track\" string");
    }
    t.track = track->get<std::string>();
    const io::Json* d = io::JsonDocument::find(jt, "duration");
    if (d == nullptr || !d->is_array() || d->size() != 2 || !(*d)[0].is_number() ||
        !((*d)[1].is_number() || ((*d)[1].is_string() && (*d)[1].get<std::string>() == "inf"))) {
      fail("\"duration\" must be [min, max] in seconds (max may be \"inf\")");
    }
    t.min_duration = (*d)[0].get<double>();
    t.max_duration = (*d)[1].is_number() ? (*d)[1].get<double>() : std::numeric_limits<double>::infinity();
    if (!(t.min_duration > 0) || !(t.max_duration >= t.min_duration) || !std::isfinite(t.min_duration)) {
      fail("bad duration: need 0 < min <= max, min finite");
    }
    t.pre = detail::facts(doc, io::JsonDocument::find(jt, "pre"), item + " pre");
    t.post = detail::facts(doc, io::JsonDocument::find(jt, "post"), item + " post");
    if (const io::Json* ref = io::JsonDocument::find(jt, "reference")) {
      if (!ref->is_string()) fail("\"reference\" must be a tasklet name");
      t.reference = ref->get<std::string>();
    }
    if (t.kind == TaskletKind::kSynchronized && t.reference.empty()) {
      fail("a sync tasklet needs a \"reference\"");
    }
    task.tasklets.push_back(std::move(t));
  }
  if (const io::Json* relations = io::JsonDocument::find(root, "relations")) {
    if (!relations->is_array()) doc.fail(*relations, "relations", "expected an array");
    task.relations.reserve(relations->size());
    for (const io::Json& jr : *relations) {
      if (!jr.is_string()) doc.fail(jr, "relation", "expected \"<tasklet> <op> <tasklet>\" with op one of <, =, !=");
      const std::string s = jr.get<std::string>();
      const std::string item = doc.where(jr) + ": relation '" + io::excerpt(s) + "'";
      std::istringstream in(s);
      std::string a, op, b, rest;
      in >> a >> op >> b;
      if (a.empty() || b.empty() || (in >> rest)) {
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
        throw InvalidInput(item, "unknown relation '" + io::excerpt(op) + "' (<, =, !=)");
      }
      const auto ia = index.find(a), ib = index.find(b);
      if (ia == index.end()) throw InvalidInput(item, "unknown tasklet '" + io::excerpt(a) + "'");
      if (ib == index.end()) throw InvalidInput(item, "unknown tasklet '" + io::excerpt(b) + "'");
      task.relations.push_back({type, ia->second, ib->second, false});
    }
  }
  return task;
}

/// Reads a task definition from JSON text. Format (docs/task.md):
/// ```
/// { "format": "fulcrum-task", "version": 1, "name": "...",
///   "pre": {"needle.state": "pierced"}, "post": {"knot.state": "tied"},
///   "tasklets": [ {"name": "pull", "kind": "2d", "track": "left", "duration": [2, 6],
///                  "pre": {...}, "post": {...}, "reference": "..."} ],
///   "relations": ["pull < wind", "wind = follow", "a != b"] }
/// ```
/// Time and memory are linear in the text.
/// @param text the document
/// @param source a name for messages (the file name)
/// @throws InvalidInput whose message starts with "source:line:column:" and names the tasklet or
///         relation (unknown tasklet, unknown relation, duplicate name, bad number, bad kind, a
///         field of the wrong type) or the JSON error (`io::JsonDocument`: syntax, nesting deeper
///         than `io::kMaxJsonDepth`, a number that overflows, a duplicate key); names and relations
///         from the file are quoted cut to `io::kMaxExcerpt` characters; nothing is returned
///         half-built, and no other exception escapes
inline Task parseTask(const std::string& text, const std::string& source = "<string>") {
  const io::JsonDocument doc(text, source);
  return parseTask(doc, doc.root());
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
