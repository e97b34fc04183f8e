/// @file
/// `InvalidInput`: the exception that setup code (files, meshes, task definitions) throws.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace fulcrum::core {

/// Thrown by setup-time code, never by loop code, when its input cannot be used. The message names
/// the offending item first ("knot.json:12: tasklet 'pull': ...", "element 41: ...") so a user can
/// find it; `item()` returns that name alone.
class InvalidInput : public std::invalid_argument {
 public:
  /// @param item the offending item: file and line, node or element id, tasklet name, parameter name
  /// @param reason what is wrong with it
  InvalidInput(std::string item, const std::string& reason)
      : std::invalid_argument(item + ": " + reason), item_(std::move(item)) {}

  /// The name of the offending item.
  [[nodiscard]] const std::string& item() const noexcept { return item_; }

 private:
  std::string item_;
};

/// The longest excerpt of outside text a message quotes [characters].
inline constexpr std::size_t kMaxExcerpt = 40;

/// A short, printable excerpt of outside text (a file's line, a name) for an `InvalidInput`
/// message: at most `max` characters, control and non-ASCII bytes shown as '?', "..." appended
/// when cut — so a hostile 1 MB line never becomes a 1 MB message.
/// @param s the text
/// @param max the longest excerpt
[[nodiscard]] inline std::string excerpt(std::string_view s, std::size_t max = kMaxExcerpt) {
  std::string out;
  const std::size_t n = s.size() < max ? s.size() : max;
  out.reserve(n + 3);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    out.push_back(c >= 0x20 && c < 0x7f ? static_cast<char>(c) : '?');
  }
  if (s.size() > max) out += "...";
  return out;
}

}  // namespace fulcrum::core

namespace fulcrum {
using core::InvalidInput;
}  // namespace fulcrum
