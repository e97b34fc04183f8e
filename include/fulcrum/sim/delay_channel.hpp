/// @file
/// `DelayChannel`: an in-process, seeded and deterministic network impairment — constant delay,
/// jitter, Bernoulli or bursty (Gilbert–Elliott) loss, reordering, duplication and outages — for
/// teleoperation experiments on a machine without netem. Fixed capacity; `send` and `receive` are
/// noexcept and allocation-free.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"

namespace fulcrum::sim {

/// Two-state Markov loss (Gilbert–Elliott): in the good state a packet is lost with `loss_good`, in
/// the bad state with `loss_bad`; per packet the state switches good → bad with `good_to_bad` and
/// bad → good with `bad_to_good`. Stationary loss: (p_gb·loss_bad + p_bg·loss_good)/(p_gb + p_bg);
/// mean bad-state run 1/p_bg packets.
struct GilbertElliott {
  double good_to_bad = 0.0;  ///< p_gb per packet
  double bad_to_good = 1.0;  ///< p_bg per packet
  double loss_good = 0.0;    ///< loss probability in the good state
  double loss_bad = 1.0;     ///< loss probability in the bad state
};

/// What a `DelayChannel` does to packets. Probabilities in [0, 1]; times in seconds.
struct ChannelOptions {
  double delay = 0.0;          ///< one-way delay [s] (a round trip is twice this on each of two channels)
  double jitter = 0.0;         ///< each packet's delay is delay·(1 + u), u uniform in [−jitter, +jitter]
  bool preserve_order = false;  ///< deliver in send order even when jitter would reorder (a FIFO link)
  double loss = 0.0;           ///< Bernoulli loss probability (used when `bursty` is false)
  bool bursty = false;         ///< use `gilbert_elliott` instead of Bernoulli loss
  GilbertElliott gilbert_elliott;  ///< the bursty loss model
  double duplicate = 0.0;      ///< probability that a delivered packet arrives twice
  double duplicate_lag = 1e-3;  ///< the copy arrives this much later [s]
  double reorder = 0.0;        ///< probability that a packet is held back by `reorder_lag` (overtaken)
  double reorder_lag = 5e-3;   ///< [s]
  std::uint64_t seed = 1;      ///< the impairments are a deterministic function of the seed and the send sequence
  std::size_t capacity = 4096;  ///< packets in flight at most
};

/// Counters of a `DelayChannel`.
struct ChannelStats {
  long sent = 0;         ///< `send` calls accepted
  long lost = 0;         ///< dropped by the loss model or an outage
  long duplicated = 0;   ///< extra copies scheduled
  long reordered = 0;    ///< packets held back on purpose
  long delivered = 0;    ///< packets returned by `receive` (copies included)
  long overflowed = 0;   ///< dropped because the channel was full
};

/// A one-directional impaired link carrying `Packet`s (copyable). Time is the caller's clock (any
/// steady epoch, seconds), passed to each call, so simulations run faster than real time and
/// repeat exactly.
/// @tparam Packet the payload type (trivially copyable types keep `send`/`receive` allocation-free)
template <class Packet>
class DelayChannel {
 public:
  /// @param options delay, jitter, loss, duplication, reordering, seed, capacity
  /// @throws InvalidInput for a negative or non-finite time, a probability outside [0, 1], or zero capacity
  explicit DelayChannel(ChannelOptions options) : options_(options), rng_(options.seed) {
    const auto time = [](double v, const char* name) {
      if (!(v >= 0.0) || !std::isfinite(v)) throw InvalidInput(name, "must be finite and non-negative");
    };
    const auto probability = [](double v, const char* name) {
      if (!(v >= 0.0 && v <= 1.0)) throw InvalidInput(name, "must be a probability in [0, 1]");
    };
    time(options.delay, "delay");
    time(options.duplicate_lag, "duplicate_lag");
    time(options.reorder_lag, "reorder_lag");
    if (!(options.jitter >= 0.0 && options.jitter <= 1.0)) throw InvalidInput("jitter", "must lie in [0, 1] (a fraction of the delay)");
    probability(options.loss, "loss");
    probability(options.duplicate, "duplicate");
    probability(options.reorder, "reorder");
    probability(options.gilbert_elliott.good_to_bad, "gilbert_elliott.good_to_bad");
    probability(options.gilbert_elliott.bad_to_good, "gilbert_elliott.bad_to_good");
    probability(options.gilbert_elliott.loss_good, "gilbert_elliott.loss_good");
    probability(options.gilbert_elliott.loss_bad, "gilbert_elliott.loss_bad");
    if (options.capacity == 0) throw InvalidInput("capacity", "must be positive");
    heap_.reserve(options.capacity);
  }

  /// Loses every packet sent in [start, end). Setup-time.
  /// @param start outage start [s]
  /// @param end outage end [s]
  /// @throws InvalidInput for a non-finite or empty interval
  void addOutage(double start, double end) {
    if (!std::isfinite(start) || !std::isfinite(end) || !(end > start)) throw InvalidInput("outage", "needs finite start < end");
    outages_.push_back({start, end});
  }

  /// Sends `packet` at time `now`: decides loss, delay, duplication and reordering. noexcept,
  /// allocation-free.
  /// @param packet the payload
  /// @param now send time [s]
  /// @return `kNonFiniteInput` for a non-finite time, `kCapacityExceeded` when the channel is full
  ///         (the packet is dropped and counted); a packet lost by the model is `kOk` (as on a network)
  [[nodiscard]] core::Status send(const Packet& packet, double now) noexcept {
    if (!std::isfinite(now)) return core::Status::kNonFiniteInput;
    ++stats_.sent;
    // Draw every random number for this packet whether or not it is used, so the impairments of one
    // packet do not shift those of the next when an option changes.
    const double u_loss = uniform(), u_state = uniform(), u_jitter = uniform(), u_dup = uniform(), u_reorder = uniform();
    bool lost = false;
    if (options_.bursty) {
      const GilbertElliott& ge = options_.gilbert_elliott;
      bad_ = bad_ ? !(u_state < ge.bad_to_good) : (u_state < ge.good_to_bad);
      lost = u_loss < (bad_ ? ge.loss_bad : ge.loss_good);
    } else {
      lost = u_loss < options_.loss;
    }
    for (const Outage& o : outages_) lost = lost || (now >= o.start && now < o.end);
    if (lost) {
      ++stats_.lost;
      return core::Status::kOk;
    }
    double arrival = now + options_.delay * (1.0 + options_.jitter * (2.0 * u_jitter - 1.0));
    if (u_reorder < options_.reorder) {
      arrival += options_.reorder_lag;
      ++stats_.reordered;
    }
    if (options_.preserve_order) arrival = std::max(arrival, last_arrival_);
    last_arrival_ = std::max(last_arrival_, arrival);
    core::Status s = push(packet, arrival);
    if (s == core::Status::kOk && u_dup < options_.duplicate) {
      if (push(packet, arrival + options_.duplicate_lag) == core::Status::kOk) ++stats_.duplicated;
    }
    return s;
  }

  /// The next packet that has arrived by `now` (earliest arrival first; ties in send order).
  /// noexcept, allocation-free.
  /// @param now the receiver's time [s]
  /// @param[out] packet the payload; untouched unless true is returned
  /// @param[out] arrival when it arrived [s] (optional)
  /// @return true when a packet was due
  bool receive(double now, Packet& packet, double* arrival = nullptr) noexcept {
    if (heap_.empty() || !(heap_.front().arrival <= now)) return false;
    std::pop_heap(heap_.begin(), heap_.end(), Later{});
    packet = heap_.back().packet;
    if (arrival != nullptr) *arrival = heap_.back().arrival;
    heap_.pop_back();
    ++stats_.delivered;
    return true;
  }

  /// Packets in flight.
  [[nodiscard]] std::size_t inFlight() const noexcept { return heap_.size(); }
  /// When the next packet in flight arrives [s] (+∞ when none is).
  [[nodiscard]] double nextArrival() const noexcept {
    return heap_.empty() ? std::numeric_limits<double>::infinity() : heap_.front().arrival;
  }
  /// The counters.
  [[nodiscard]] const ChannelStats& stats() const noexcept { return stats_; }
  /// The options.
  [[nodiscard]] const ChannelOptions& options() const noexcept { return options_; }

 private:
  struct InFlight {
    double arrival;
    long order;
    Packet packet;
  };
  struct Later {  // min-heap on (arrival, order)
    bool operator()(const InFlight& a, const InFlight& b) const noexcept {
      return a.arrival != b.arrival ? a.arrival > b.arrival : a.order > b.order;
    }
  };
  struct Outage {
    double start, end;
  };

  double uniform() noexcept { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }  // [0, 1), 53 bits

  [[nodiscard]] core::Status push(const Packet& packet, double arrival) noexcept {
    if (heap_.size() >= options_.capacity) {
      ++stats_.overflowed;
      return core::Status::kCapacityExceeded;
    }
    heap_.push_back(InFlight{arrival, order_++, packet});  // capacity reserved: no allocation
    std::push_heap(heap_.begin(), heap_.end(), Later{});
    return core::Status::kOk;
  }

  ChannelOptions options_;
  std::mt19937_64 rng_;
  std::vector<InFlight> heap_;
  std::vector<Outage> outages_;
  ChannelStats stats_;
  double last_arrival_ = -std::numeric_limits<double>::infinity();
  long order_ = 0;
  bool bad_ = false;
};

}  // namespace fulcrum::sim
