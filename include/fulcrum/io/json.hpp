/// @file
/// The one JSON layer of fulcrum's file readers (task files, the system configuration, knowledge
/// bases, the boundary scorer's parameters): `JsonDocument` parses a text once, refuses what no
/// reader should have to handle — malformed syntax, invalid UTF-8, nesting deeper than
/// `kMaxJsonDepth`, numbers that overflow a double, duplicate keys — and keeps the source position
/// of every value, so that a reader's message names "file:line:column: item". Its typed accessors
/// (`at`, `number`, `string`, `integer`, …) throw `fulcrum::InvalidInput` and nothing else; no
/// nlohmann exception leaves this header. Setup-time code; memory and time are linear in the text.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "fulcrum/core/invalid_input.hpp"

namespace fulcrum::io {

/// The deepest nesting of arrays and objects a reader accepts (fulcrum's own files need 5). Deeper
/// documents are refused before they are parsed, so no reader recurses on outside data.
inline constexpr int kMaxJsonDepth = 64;

using core::excerpt;
using core::kMaxExcerpt;

/// JSON values with their keys in document order (what the position map relies on).
using Json = nlohmann::ordered_json;

/// A parsed JSON text with the position of every value.
///
/// Refused at construction, each with `InvalidInput("source:line:column", why)`: a syntax or UTF-8
/// error (nlohmann's message, cut), nesting deeper than `max_depth`, a number whose magnitude
/// overflows a double ("1e400"), a key that appears twice in one object. The document is neither
/// copyable nor movable: positions are keyed by the values' addresses.
class JsonDocument {
 public:
  /// @param text the document
  /// @param source a name for messages (the file name)
  /// @param max_depth the deepest nesting accepted
  /// @throws InvalidInput as above
  JsonDocument(std::string_view text, std::string source, int max_depth = kMaxJsonDepth)
      : source_(std::move(source)) {
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') line_starts_.push_back(i + 1);
    checkTokens(text, max_depth);
    try {
      root_ = Json::parse(text.begin(), text.end());
    } catch (const nlohmann::json::parse_error& e) {
      const std::size_t byte = e.byte == 0 ? 0 : e.byte - 1;
      throw InvalidInput(position(byte < text.size() ? byte : text.size()),
                         "JSON syntax error: " + excerpt(e.what(), 160));
    } catch (const nlohmann::json::exception& e) {
      throw InvalidInput(source_, "JSON error: " + excerpt(e.what(), 160));
    }
    indexValues(text);
  }
  JsonDocument(const JsonDocument&) = delete;
  JsonDocument& operator=(const JsonDocument&) = delete;

  /// The document's top-level value.
  [[nodiscard]] const Json& root() const noexcept { return root_; }
  /// The name given for messages.
  [[nodiscard]] const std::string& source() const noexcept { return source_; }

  /// "source:line:column" (1-based) of a value of this document; the source alone for any other.
  /// @param value a value of `root()`
  [[nodiscard]] std::string where(const Json& value) const {
    const auto it = offset_.find(&value);
    return it == offset_.end() ? source_ : position(it->second);
  }

  /// Throws `InvalidInput(where(value) + ": " + item, why)`.
  /// @param value the offending value (its position is reported)
  /// @param item its name ("general.rate"; empty: the position alone)
  /// @param why what is wrong
  [[noreturn]] void fail(const Json& value, const std::string& item, const std::string& why) const {
    throw InvalidInput(item.empty() ? where(value) : where(value) + ": " + item, why);
  }

  /// The member `key` of `object`, or nullptr when `object` is not an object or has no such member.
  /// @param object the object
  /// @param key the member's name
  [[nodiscard]] static const Json* find(const Json& object, std::string_view key) {
    if (!object.is_object()) return nullptr;
    const auto it = object.find(key);
    return it == object.end() ? nullptr : &*it;
  }
  /// The member `key` of `object`.
  /// @param object the object
  /// @param key the member's name
  /// @param path the object's name in messages ("general")
  /// @throws InvalidInput "path.key: missing" at the object
  [[nodiscard]] const Json& at(const Json& object, std::string_view key, const std::string& path) const {
    const Json* v = find(object, key);
    if (v == nullptr) {
      fail(object, join(path, key), object.is_object() ? "missing" : "missing (" + path + " is no object)");
    }
    return *v;
  }
  /// A finite number.
  /// @param v the value
  /// @param path its name in messages
  /// @throws InvalidInput "path: expected a number"
  [[nodiscard]] double number(const Json& v, const std::string& path) const {
    if (!v.is_number()) fail(v, path, "expected a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(v, path, "not finite");
    return x;
  }
  /// A finite number in [lo, hi].
  /// @param v the value
  /// @param path its name in messages
  /// @param lo, hi the range
  /// @throws InvalidInput naming the range
  [[nodiscard]] double number(const Json& v, const std::string& path, double lo, double hi) const {
    const double x = number(v, path);
    if (!(x >= lo && x <= hi)) fail(v, path, "must be in [" + shortest(lo) + ", " + shortest(hi) + "]");
    return x;
  }
  /// An integer in [lo, hi] (no fraction, no exponent).
  /// @param v the value
  /// @param path its name in messages
  /// @param lo, hi the range
  /// @throws InvalidInput naming the range
  [[nodiscard]] std::int64_t integer(const Json& v, const std::string& path, std::int64_t lo,
                                     std::int64_t hi) const {
    const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!v.is_number_integer()) fail(v, path, "expected an integer in " + range);
    if (v.is_number_unsigned() &&
        v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      fail(v, path, "must be in " + range);
    const auto x = v.get<std::int64_t>();
    if (x < lo || x > hi) fail(v, path, "must be in " + range);
    return x;
  }
  /// A string.
  /// @param v the value
  /// @param path its name in messages
  /// @throws InvalidInput "path: expected a string"
  [[nodiscard]] std::string string(const Json& v, const std::string& path) const {
    if (!v.is_string()) fail(v, path, "expected a string");
    return v.get<std::string>();
  }
  /// A boolean.
  /// @param v the value
  /// @param path its name in messages
  /// @throws InvalidInput "path: expected true or false"
  [[nodiscard]] bool boolean(const Json& v, const std::string& path) const {
    if (!v.is_boolean()) fail(v, path, "expected true or false");
    return v.get<bool>();
  }

  /// "path.key", or "key" for an empty path.
  /// @param path the parent's name
  /// @param key the member's name
  [[nodiscard]] static std::string join(const std::string& path, std::string_view key) {
    return path.empty() ? std::string(key) : path + "." + std::string(key);
  }
  /// The shortest decimal that reads back as `x` (what messages print for numbers).
  /// @param x the number
  [[nodiscard]] static std::string shortest(double x) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, x);
    return {buf, r.ptr};
  }

 private:
  [[nodiscard]] std::pair<std::size_t, std::size_t> lineColumn(std::size_t byte) const {
    // line_starts_ holds the starts of lines 2, 3, ...
    std::size_t lo = 0, hi = line_starts_.size();
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (line_starts_[mid] <= byte) lo = mid + 1; else hi = mid;
    }
    const std::size_t start = lo == 0 ? 0 : line_starts_[lo - 1];
    return {lo + 1, byte - start + 1};
  }
  [[nodiscard]] std::string position(std::size_t byte) const {
    const auto [l, c] = lineColumn(byte);
    return source_ + ":" + std::to_string(l) + ":" + std::to_string(c);
  }

  // Before nlohmann sees the text: nesting depth and numbers that overflow, at their positions.
  void checkTokens(std::string_view t, int max_depth) const {
    int depth = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const char c = t[i];
      if (c == '"') {
        for (++i; i < t.size() && t[i] != '"'; ++i)
          if (t[i] == '\\') ++i;
      } else if (c == '[' || c == '{') {
        if (++depth > max_depth)
          throw InvalidInput(position(i), "nested deeper than " + std::to_string(max_depth) + " levels");
      } else if (c == ']' || c == '}') {
        --depth;
      } else if (c == '-' || (c >= '0' && c <= '9')) {
        std::size_t j = i;
        bool negative_exponent = false;
        while (j < t.size() && (t[j] == '-' || t[j] == '+' || t[j] == '.' || t[j] == 'e' ||
                                t[j] == 'E' || (t[j] >= '0' && t[j] <= '9'))) {
          if ((t[j] == 'e' || t[j] == 'E') && j + 1 < t.size() && t[j + 1] == '-') negative_exponent = true;
          ++j;
        }
        double x = 0.0;
        const auto r = std::from_chars(t.data() + i, t.data() + j, x);
        if (r.ec == std::errc::result_out_of_range && !negative_exponent)
          throw InvalidInput(position(i), "number out of range '" + excerpt(t.substr(i, j - i)) + "'");
        i = j - 1;
      }
    }
  }

  // After a successful parse: the start of every value in document (pre-)order, keys checked for
  // duplicates per object, then matched with a pre-order walk of the parsed values.
  void indexValues(std::string_view t) {
    std::vector<std::size_t> starts;
    struct Frame {
      bool object;
      std::unordered_set<std::string_view> keys;
    };
    std::vector<Frame> stack;
    std::size_t i = 0;
    const auto ws = [&] {
      while (i < t.size() && (t[i] == ' ' || t[i] == '\t' || t[i] == '\n' || t[i] == '\r')) ++i;
    };
    const auto skipString = [&] {  // at the opening quote; returns the raw contents
      const std::size_t from = ++i;
      while (i < t.size() && t[i] != '"') i += t[i] == '\\' ? 2 : 1;
      const std::string_view s = t.substr(from, (i < t.size() ? i : t.size()) - from);
      ++i;
      return s;
    };
    const auto key = [&] {  // at a key's opening quote, inside an object frame
      const std::size_t at = i;
      const std::string_view k = skipString();
      if (!stack.back().keys.insert(k).second)
        throw InvalidInput(position(at), "duplicate key '" + excerpt(k) + "'");
      ws();
      ++i;  // ':'
    };
    bool expect_value = true;
    while (i < t.size()) {
      ws();
      if (i >= t.size()) break;
      if (expect_value) {
        starts.push_back(i);
        const char c = t[i];
        if (c == '{' || c == '[') {
          stack.push_back({c == '{', {}});
          ++i;
          ws();
          if (i < t.size() && (t[i] == '}' || t[i] == ']')) {
            stack.pop_back();
            ++i;
            expect_value = false;
          } else if (c == '{') {
            key();
          }
          continue;
        }
        if (c == '"') {
          (void)skipString();
        } else {
          while (i < t.size() && t[i] != ',' && t[i] != ']' && t[i] != '}' && t[i] != ' ' &&
                 t[i] != '\t' && t[i] != '\n' && t[i] != '\r')
            ++i;
        }
        expect_value = false;
        continue;
      }
      if (stack.empty()) break;
      const char c = t[i++];
      if (c == ',') {
        expect_value = true;
        if (stack.back().object) {
          ws();
          key();
        }
      } else {  // '}' or ']'
        stack.pop_back();
      }
    }
    // Pre-order walk; depth is bounded by kMaxJsonDepth-style checks above, an explicit stack keeps
    // it independent of the limit.
    std::vector<const Json*> todo{&root_};
    std::size_t k = 0;
    offset_.reserve(starts.size());
    while (!todo.empty()) {
      const Json* v = todo.back();
      todo.pop_back();
      if (k < starts.size()) offset_.emplace(v, starts[k]);
      ++k;
      if (v->is_structured()) {
        const std::size_t mark = todo.size();
        for (const Json& child : *v) todo.push_back(&child);
        std::reverse(todo.begin() + static_cast<std::ptrdiff_t>(mark), todo.end());
      }
    }
    if (k != starts.size()) throw InvalidInput(source_, "duplicate keys (written differently)");
  }

  std::string source_;
  Json root_;
  std::vector<std::size_t> line_starts_;
  std::unordered_map<const Json*, std::size_t> offset_;
};

}  // namespace fulcrum::io
