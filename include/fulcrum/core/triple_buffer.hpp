/// @file
/// `TripleBuffer`: one writer publishes values, one reader takes the newest, neither ever blocks
/// (wait-free; one atomic exchange each).
#pragma once

#include <array>
#include <atomic>

namespace fulcrum::core {

/// A single-writer, single-reader triple buffer. The writer fills `back()` and calls `publish()`; the
/// reader calls `read()` and gets the newest published value (or the one it had, if nothing new).
/// The three slots are constructed once from a prototype, so a value type holding heap storage
/// (an `Eigen::VectorXd` of fixed length) is never reallocated by copy-assignment of the same size.
template <class T>
class TripleBuffer {
 public:
  /// @param prototype copied into the three slots
  explicit TripleBuffer(const T& prototype) : slots_{prototype, prototype, prototype} {}

  /// The slot the writer fills next (writer thread only).
  [[nodiscard]] T& back() noexcept { return slots_[static_cast<std::size_t>(back_)]; }

  /// Publishes `back()` as the newest value and takes another slot as the next back (writer only).
  void publish() noexcept { back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & kIndex; }

  /// The newest published value (reader thread only); valid until the reader's next `read()`.
  [[nodiscard]] const T& read() noexcept {
    if ((middle_.load(std::memory_order_acquire) & kFresh) != 0) {
      front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    }
    return slots_[static_cast<std::size_t>(front_)];
  }

  /// True once anything was published and not yet taken by `read()`.
  [[nodiscard]] bool fresh() const noexcept { return (middle_.load(std::memory_order_acquire) & kFresh) != 0; }

 private:
  static constexpr int kFresh = 4, kIndex = 3;
  std::array<T, 3> slots_;
  std::atomic<int> middle_{1};
  int front_ = 0, back_ = 2;
};

}  // namespace fulcrum::core
