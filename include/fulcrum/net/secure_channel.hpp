/// @file
/// Authenticated encryption of teleoperation packets (libsodium's IETF ChaCha20-Poly1305): one key
/// per direction, the nonce is the packet's sequence number, and the receiver keeps a sliding replay
/// window. Not tied to sockets: `seal` and `open` work on caller-owned byte buffers. Both are loop
/// code: noexcept, allocation-free, a status for every rejection, counted.
#pragma once

#include <sodium.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/wire.hpp"

namespace fulcrum::net {

/// A 256-bit key.
using Key = std::array<std::uint8_t, 32>;

/// The two directions of a teleoperation link.
enum class Direction : std::uint8_t {
  kMasterToSlave = 0,  ///< commands
  kSlaveToMaster = 1,  ///< reports
};

/// Initialises libsodium once (thread-safe, idempotent).
/// @throws InvalidInput if libsodium cannot initialise (no entropy source)
inline void initSodium() {
  if (sodium_init() < 0) throw InvalidInput("libsodium", "sodium_init failed (no usable random source?)");
}

/// The key of one direction of one session, derived from a long-term 256-bit link key with
/// libsodium's KDF (BLAKE2b): subkey id = 2·session + direction, context "fulcrum1". A new session
/// id for every connection keeps (key, nonce) pairs unique although sequence numbers restart at 1.
/// @param link_key the shared long-term key
/// @param session a session number never reused with this link key
/// @param direction which way the key protects
[[nodiscard]] inline Key deriveDirectionKey(const Key& link_key, std::uint32_t session, Direction direction) {
  initSodium();
  Key k{};
  const std::uint64_t id = 2ULL * session + static_cast<std::uint64_t>(direction);
  if (crypto_kdf_derive_from_key(k.data(), k.size(), id, "fulcrum1", link_key.data()) != 0)
    throw InvalidInput("link_key", "key derivation failed");
  return k;
}

/// Wire layout of a sealed packet: a 12-byte header sent in clear but authenticated (magic 0x46,
/// version, direction, payload kind, 64-bit sequence number), the encrypted payload, a 16-byte tag.
struct PacketLayout {
  static constexpr std::size_t kHeader = 12;                                     ///< header bytes
  static constexpr std::size_t kTag = crypto_aead_chacha20poly1305_ietf_ABYTES;  ///< tag bytes
  static constexpr std::uint8_t kMagic = 0x46;                                   ///< 'F'
  static constexpr std::uint8_t kVersion = 1;                                    ///< wire version
  /// Sealed size for a payload of `payload` bytes.
  [[nodiscard]] static constexpr std::size_t sealedSize(std::size_t payload) noexcept {
    return kHeader + payload + kTag;
  }
};

/// The sending half of one direction: seals payloads with an increasing sequence number.
class PacketSealer {
 public:
  /// @param key this direction's key (`deriveDirectionKey`)
  /// @param direction the direction (in the header and the nonce)
  PacketSealer(const Key& key, Direction direction) : key_(key), direction_(direction) { initSodium(); }
  ~PacketSealer() { sodium_memzero(key_.data(), key_.size()); }
  PacketSealer(const PacketSealer&) = delete;
  PacketSealer& operator=(const PacketSealer&) = delete;

  /// Seals `payload` into `out` with the next sequence number.
  /// @param kind payload kind (in the authenticated header)
  /// @param payload plaintext bytes
  /// @param size their number
  /// @param out buffer of `capacity` bytes
  /// @param capacity its size
  /// @param[out] written bytes written (`PacketLayout::sealedSize(size)`)
  /// @return `kCapacityExceeded` for a too small buffer or an exhausted sequence (nothing written)
  [[nodiscard]] core::Status seal(std::uint8_t kind, const std::uint8_t* payload, std::size_t size, std::uint8_t* out,
                    std::size_t capacity, std::size_t& written) noexcept {
    const std::size_t total = PacketLayout::sealedSize(size);
    if (capacity < total || sequence_ == ~std::uint64_t{0}) return core::Status::kCapacityExceeded;
    const std::uint64_t seq = ++sequence_;
    out[0] = PacketLayout::kMagic;
    out[1] = PacketLayout::kVersion;
    out[2] = static_cast<std::uint8_t>(direction_);
    out[3] = kind;
    core::wire::putU64(out + 4, seq);
    const auto nonce = makeNonce(direction_, seq);
    unsigned long long clen = 0;
    crypto_aead_chacha20poly1305_ietf_encrypt(out + PacketLayout::kHeader, &clen, payload, size, out,
                                              PacketLayout::kHeader, nullptr, nonce.data(), key_.data());
    written = PacketLayout::kHeader + static_cast<std::size_t>(clen);
    return core::Status::kOk;
  }
  /// The last sequence number used (0: none yet).
  [[nodiscard]] std::uint64_t sequence() const noexcept { return sequence_; }

  /// The 12-byte IETF nonce: the direction byte, three zero bytes, the 64-bit sequence number.
  /// @param direction the direction
  /// @param seq the sequence number
  [[nodiscard]] static std::array<std::uint8_t, 12> makeNonce(Direction direction,
                                                              std::uint64_t seq) noexcept {
    std::array<std::uint8_t, 12> n{};
    n[0] = static_cast<std::uint8_t>(direction);
    core::wire::putU64(n.data() + 4, seq);
    return n;
  }

 private:
  Key key_;
  Direction direction_;
  std::uint64_t sequence_ = 0;
};

/// What a `PacketOpener` has seen.
struct OpenerCounters {
  std::uint64_t accepted = 0;       ///< authentic, new packets
  std::uint64_t malformed = 0;      ///< wrong size, magic, version or direction
  std::uint64_t rejected_auth = 0;  ///< failed authentication: forged, corrupted, or under another key
  std::uint64_t replayed = 0;       ///< authentic but already accepted (duplicates, replays)
  std::uint64_t too_old = 0;        ///< authentic but older than the replay window
};

/// The receiving half of one direction: authenticates, decrypts and rejects replays with a sliding
/// 1024-packet window (the window moves only for authentic packets, so forgeries cannot shift it).
class PacketOpener {
 public:
  static constexpr std::uint64_t kWindow = 1024;  ///< packets behind the newest that can still arrive
  /// The largest payload `open` accepts [bytes]: it decrypts into a buffer of this size, so the
  /// caller's payload is written only for an authentic, new packet.
  static constexpr std::size_t kMaxPayload = 1024;

  /// @param key this direction's key
  /// @param direction the direction expected in the header
  PacketOpener(const Key& key, Direction direction) : key_(key), direction_(direction) { initSodium(); }
  ~PacketOpener() { sodium_memzero(key_.data(), key_.size()); }
  PacketOpener(const PacketOpener&) = delete;
  PacketOpener& operator=(const PacketOpener&) = delete;

  /// Opens a sealed packet.
  /// @param packet the received bytes
  /// @param size their number
  /// @param[out] payload buffer for the plaintext, `capacity` bytes
  /// @param capacity its size
  /// @param[out] written plaintext bytes
  /// @param[out] kind the payload kind from the header
  /// @param[out] sequence the packet's sequence number
  /// @return `kMalformed`, `kAuthenticationFailed`, `kReplayed` (duplicate or older than the window),
  ///         `kCapacityExceeded` (payload buffer too small, or larger than `kMaxPayload`); outputs
  ///         (payload included) untouched unless `kOk`
  [[nodiscard]] core::Status open(const std::uint8_t* packet, std::size_t size, std::uint8_t* payload, std::size_t capacity,
                    std::size_t& written, std::uint8_t& kind, std::uint64_t& sequence) noexcept {
    if (size < PacketLayout::sealedSize(0) || packet[0] != PacketLayout::kMagic ||
        packet[1] != PacketLayout::kVersion || packet[2] != static_cast<std::uint8_t>(direction_)) {
      ++counters_.malformed;
      return core::Status::kMalformed;
    }
    const std::size_t plain = size - PacketLayout::kHeader - PacketLayout::kTag;
    if (plain > capacity || plain > kMaxPayload) {
      ++counters_.malformed;
      return core::Status::kCapacityExceeded;
    }
    const std::uint64_t seq = core::wire::getU64(packet + 4);
    if (seq == 0 || (newest_ >= kWindow && seq <= newest_ - kWindow)) {
      // Cheap pre-check before the MAC; counted once authentic status is unknown, so as too old.
      ++counters_.too_old;
      return core::Status::kReplayed;
    }
    const auto nonce = PacketSealer::makeNonce(direction_, seq);
    unsigned long long mlen = 0;
    if (crypto_aead_chacha20poly1305_ietf_decrypt(scratch_.data(), &mlen, nullptr, packet + PacketLayout::kHeader,
                                                  size - PacketLayout::kHeader, packet, PacketLayout::kHeader,
                                                  nonce.data(), key_.data()) != 0) {
      ++counters_.rejected_auth;
      return core::Status::kAuthenticationFailed;
    }
    if (!markSeen(seq)) {
      sodium_memzero(scratch_.data(), static_cast<std::size_t>(mlen));
      ++counters_.replayed;
      return core::Status::kReplayed;
    }
    std::memcpy(payload, scratch_.data(), static_cast<std::size_t>(mlen));
    sodium_memzero(scratch_.data(), static_cast<std::size_t>(mlen));
    ++counters_.accepted;
    written = static_cast<std::size_t>(mlen);
    kind = packet[3];
    sequence = seq;
    return core::Status::kOk;
  }

  /// The counters.
  [[nodiscard]] const OpenerCounters& counters() const noexcept { return counters_; }
  /// The newest accepted sequence number.
  [[nodiscard]] std::uint64_t newest() const noexcept { return newest_; }

 private:
  // Window bit for seq; true if it was new (and marks it).
  bool markSeen(std::uint64_t seq) noexcept {
    if (seq > newest_) {
      const std::uint64_t shift = seq - newest_;
      if (shift >= kWindow) {
        seen_.fill(0);
      } else {
        for (std::uint64_t s = newest_ + 1; s < seq; ++s) clearBit(s);  // the skipped ones are unseen
      }
      newest_ = seq;
      setBit(seq);
      return true;
    }
    if (testBit(seq)) return false;
    setBit(seq);
    return true;
  }
  void setBit(std::uint64_t s) noexcept { seen_[(s / 64) % (kWindow / 64)] |= (1ULL << (s % 64)); }
  void clearBit(std::uint64_t s) noexcept { seen_[(s / 64) % (kWindow / 64)] &= ~(1ULL << (s % 64)); }
  [[nodiscard]] bool testBit(std::uint64_t s) const noexcept {
    return (seen_[(s / 64) % (kWindow / 64)] >> (s % 64)) & 1ULL;
  }

  Key key_;
  Direction direction_;
  std::uint64_t newest_ = 0;
  std::array<std::uint64_t, kWindow / 64> seen_{};
  std::array<std::uint8_t, kMaxPayload> scratch_{};  // plaintext until the packet is accepted
  OpenerCounters counters_;
};

}  // namespace fulcrum::net
