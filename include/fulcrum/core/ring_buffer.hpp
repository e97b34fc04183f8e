/// @file
/// `RingBuffer`: a fixed-capacity FIFO for histories and delay lines; never allocates.
#pragma once

#include <array>
#include <cstddef>
#include <type_traits>

#include "fulcrum/core/assert.hpp"
#include "fulcrum/core/status.hpp"

namespace fulcrum::core {

/// A FIFO of at most `Capacity` elements stored inline (no heap). Index 0 is the oldest element.
///
/// Two ways to add: `push` overwrites the oldest element when full (a history or delay line), and
/// `tryPush` refuses with `kCapacityExceeded` (a queue that must not lose data). All operations are
/// O(1) and `noexcept`.
/// @tparam T element type: default-constructible, copy-assignable, and a copy that does not throw
/// @tparam Capacity maximum number of elements, > 0
template <class T, std::size_t Capacity>
class RingBuffer {
  static_assert(Capacity > 0, "RingBuffer needs a capacity of at least one element");
  static_assert(std::is_default_constructible_v<T>, "RingBuffer elements must be default-constructible");
  // Eigen's fixed-size types do not declare their copy noexcept, but never throw: require copyable only.
  static_assert(std::is_copy_assignable_v<T>, "RingBuffer elements must be copy-assignable");

 public:
  /// Element type.
  using value_type = T;

  /// Appends `value` as the newest element; when full, the oldest is dropped.
  /// @return true if an element was dropped to make room
  bool push(const T& value) noexcept {
    const bool overwrote = full();
    data_[(head_ + size_) % Capacity] = value;
    if (overwrote) {
      head_ = (head_ + 1) % Capacity;
    } else {
      ++size_;
    }
    return overwrote;
  }

  /// Appends `value` unless the buffer is full.
  /// @return `kOk`, or `kCapacityExceeded` (buffer unchanged)
  [[nodiscard]] Status tryPush(const T& value) noexcept {
    if (full()) return Status::kCapacityExceeded;
    data_[(head_ + size_) % Capacity] = value;
    ++size_;
    return Status::kOk;
  }

  /// Removes the oldest element into `out`.
  /// @return `kOk`, or `kNotReady` when empty (`out` untouched)
  [[nodiscard]] Status popFront(T& out) noexcept {
    if (empty()) return Status::kNotReady;
    out = data_[head_];
    head_ = (head_ + 1) % Capacity;
    --size_;
    return Status::kOk;
  }

  /// Removes the `n` oldest elements (all of them if n ≥ size()).
  void dropFront(std::size_t n) noexcept {
    if (n >= size_) {
      clear();
      return;
    }
    head_ = (head_ + n) % Capacity;
    size_ -= n;
  }

  /// The i-th element, 0 = oldest. Asserts i < size().
  [[nodiscard]] const T& operator[](std::size_t i) const noexcept {
    FULCRUM_ASSERT(i < size_, "RingBuffer index out of range");
    return data_[(head_ + i) % Capacity];
  }
  /// The i-th element, 0 = oldest. Asserts i < size().
  [[nodiscard]] T& operator[](std::size_t i) noexcept {
    FULCRUM_ASSERT(i < size_, "RingBuffer index out of range");
    return data_[(head_ + i) % Capacity];
  }

  /// Copies the i-th element (0 = oldest) into `out`.
  /// @return `kOk`, or `kOutOfRange` (`out` untouched)
  [[nodiscard]] Status at(std::size_t i, T& out) const noexcept {
    if (i >= size_) return Status::kOutOfRange;
    out = data_[(head_ + i) % Capacity];
    return Status::kOk;
  }

  /// The k-th newest element, 0 = newest. Asserts k < size().
  [[nodiscard]] const T& fromNewest(std::size_t k) const noexcept {
    FULCRUM_ASSERT(k < size_, "RingBuffer index out of range");
    return data_[(head_ + size_ - 1 - k) % Capacity];
  }

  /// The oldest element. Asserts !empty().
  [[nodiscard]] const T& front() const noexcept { return (*this)[0]; }
  /// The newest element. Asserts !empty().
  [[nodiscard]] const T& back() const noexcept { return fromNewest(0); }

  /// Number of stored elements.
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  /// The fixed capacity.
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return Capacity; }
  /// True when no element is stored.
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  /// True when size() == capacity().
  [[nodiscard]] bool full() const noexcept { return size_ == Capacity; }
  /// Removes every element (storage is kept).
  void clear() noexcept {
    head_ = 0;
    size_ = 0;
  }

 private:
  std::array<T, Capacity> data_{};
  std::size_t head_ = 0;  // index of the oldest element
  std::size_t size_ = 0;
};

}  // namespace fulcrum::core
