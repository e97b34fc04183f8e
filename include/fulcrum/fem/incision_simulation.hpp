/// @file
/// `IncisionSimulation`: the multi-rate XFEM object of the incision loop — deformation at 30–60 Hz
/// and topology updates on blade events in a worker thread; the 1 kHz haptic query reads the newest
/// published contact state lock-free, never blocks, never allocates.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <new>
#include <thread>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "fulcrum/core/assert.hpp"
#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/triple_buffer.hpp"
#include "fulcrum/fem/xfem_body.hpp"

namespace fulcrum::fem {

/// What the deformation thread publishes after each step: everything the haptic loop needs.
struct ContactSnapshot {
  Eigen::VectorXd reaction;   ///< 3c reaction at the contact nodes after the step [N]
  Eigen::VectorXd u_contact;  ///< 3c contact displacement the step used [m]
  Eigen::MatrixXd stiffness;  ///< 3c×3c condensed contact stiffness K* [N/m]
  long step = 0;              ///< deformation steps done (0: nothing published yet)
  int enriched_dofs = 0;      ///< enriched dofs at that step
  core::Status status = core::Status::kNotReady;  ///< the step's status
};

/// Multi-rate incision simulation. Threads: one haptic thread calls `setContactDisplacement` and
/// `contactForce` (wait-free, noexcept, allocation-free); any other thread may call
/// `addBladeSegment`; the worker (started by `start()`) owns the body.
/// @tparam Backend sparse LDLᵀ backend of the body
template <SparseLdltBackend Backend = CholmodLdlt>
class IncisionSimulation {
 public:
  /// Builds and factors the body (see `XfemBody`).
  /// @param mesh validated mesh (must outlive the simulation)
  /// @param fixed clamped nodes
  /// @param contact nodes under the scalpel (c ≥ 1)
  /// @param options body options; `options.dt` is also the worker's period
  /// @throws InvalidInput as `XfemBody`, or for an empty contact set
  IncisionSimulation(const TetMesh& mesh, const std::vector<int>& fixed, const std::vector<int>& contact, const BodyOptions& options)
      : body_(checked(mesh, contact), fixed, contact, options),
        command_(Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(contact.size()))),
        snapshots_(initialSnapshot(body_)),
        du_(Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(contact.size()))) {
    worker_command_ = command_.read();
  }
  ~IncisionSimulation() { stop(); }
  IncisionSimulation(const IncisionSimulation&) = delete;
  IncisionSimulation& operator=(const IncisionSimulation&) = delete;

  /// Starts the worker: every `dt` it applies queued blade segments (a topology update when new
  /// elements are cut), steps the body with the newest contact displacement and publishes a snapshot.
  void start() {
    if (worker_.joinable()) return;
    running_ = true;
    worker_ = std::thread([this] { run(); });
  }
  /// Stops and joins the worker (idempotent).
  void stop() {
    running_ = false;
    if (worker_.joinable()) worker_.join();
  }

  /// Haptic thread: the newest contact displacement (3c [m]) for the next deformation step.
  /// @return `kInvalidArgument` (wrong size), `kNonFiniteInput`; nothing published then
  [[nodiscard]] core::Status setContactDisplacement(const Eigen::VectorXd& u_contact) noexcept {
    FULCRUM_ASSERT(u_contact.size() == du_.size(), "a size mismatch is a programming error");
    if (u_contact.size() != du_.size()) return core::Status::kInvalidArgument;
    if (!core::allFinite(u_contact)) return core::Status::kNonFiniteInput;
    command_.back() = u_contact;
    command_.publish();
    return core::Status::kOk;
  }

  /// Haptic thread: contact force for contact displacement `u_contact` from the newest snapshot,
  /// f = f_last + K*·(u_contact − u_last): no solve, no lock, no allocation.
  /// @param u_contact 3c contact displacement [m]
  /// @param[out] f 3c reaction [N]; untouched unless `kOk`
  /// @return `kNotReady` before the first step, `kInvalidArgument`, `kNonFiniteInput`
  [[nodiscard]] core::Status contactForce(const Eigen::VectorXd& u_contact, Eigen::VectorXd& f) noexcept {
    FULCRUM_ASSERT(u_contact.size() == du_.size() && f.size() == du_.size(), "a size mismatch is a programming error");
    if (u_contact.size() != du_.size() || f.size() != du_.size()) return core::Status::kInvalidArgument;
    if (!core::allFinite(u_contact)) return core::Status::kNonFiniteInput;
    const ContactSnapshot& s = snapshots_.read();
    if (s.step == 0) return core::Status::kNotReady;
    du_ = u_contact - s.u_contact;
    f = s.reaction;
    f.noalias() += s.stiffness * du_;
    return core::Status::kOk;
  }

  /// Haptic thread: the newest snapshot (valid until the haptic thread's next read).
  [[nodiscard]] const ContactSnapshot& snapshot() noexcept { return snapshots_.read(); }

  /// Any non-haptic thread: the blade's edge moved to (tip, heel) [m]. Validated here (throws
  /// `InvalidInput` as `CutSurface::addBladeSegment`, nothing queued); applied by the worker.
  void addBladeSegment(const Eigen::Vector3d& tip, const Eigen::Vector3d& heel) {
    const std::lock_guard<std::mutex> lock(cut_mutex_);
    pending_.addBladeSegment(tip, heel);
    cut_dirty_ = true;
  }

  /// One worker iteration, synchronously (for tests and single-threaded use; not while started).
  /// @return the step's status
  [[nodiscard]] core::Status stepOnce() { return iterate(); }

  /// The body (worker-owned: read it only while the worker is stopped).
  [[nodiscard]] const XfemBody<Backend>& body() const noexcept { return body_; }
  /// Topology updates applied so far.
  [[nodiscard]] long topologyUpdates() const noexcept { return topology_updates_.load(); }

 private:
  static const TetMesh& checked(const TetMesh& mesh, const std::vector<int>& contact) {
    if (contact.empty()) throw InvalidInput("contact", "the incision simulation needs at least one contact node");
    return mesh;
  }

  static ContactSnapshot initialSnapshot(const XfemBody<Backend>& body) {
    ContactSnapshot s;
    s.reaction = body.reaction();
    s.u_contact = Eigen::VectorXd::Zero(body.reaction().size());
    s.stiffness = body.contactStiffness();
    return s;
  }

  [[nodiscard]] core::Status iterate() {
    bool cut = false;
    {
      const std::lock_guard<std::mutex> lock(cut_mutex_);
      if (cut_dirty_) {
        surface_ = pending_;
        cut_dirty_ = false;
        cut = true;
      }
    }
    core::Status cut_status = core::Status::kOk;
    if (cut) {
      try {
        (void)body_.cut(surface_);
        ++topology_updates_;
      } catch (const InvalidInput&) {
        cut_status = core::Status::kSingular;  // the cut would leave a part floating free: not applied
      } catch (const std::bad_alloc&) {
        cut_status = core::Status::kCapacityExceeded;
      }
    } else {
      try {
        (void)body_.adoptRefactor();  // a background factor that finished since the last cut
      } catch (const std::bad_alloc&) {
        cut_status = core::Status::kCapacityExceeded;
      }
    }
    worker_command_ = command_.read();
    const core::Status s = cut_status != core::Status::kOk ? cut_status : body_.step(worker_command_);
    ContactSnapshot& out = snapshots_.back();
    out.reaction = body_.reaction();
    out.u_contact = worker_command_;
    out.stiffness = body_.contactStiffness();
    out.step = ++steps_;
    out.enriched_dofs = body_.enrichment().enrichedDofCount();
    out.status = s;
    snapshots_.publish();
    return s;
  }

  void run() {
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(body_.options().dt));
    auto next = std::chrono::steady_clock::now();
    while (running_.load()) {
      (void)iterate();
      next += period;
      const auto now = std::chrono::steady_clock::now();
      if (next < now) next = now;  // overran: do not try to catch up
      std::this_thread::sleep_until(next);
    }
  }

  XfemBody<Backend> body_;
  core::TripleBuffer<Eigen::VectorXd> command_;
  core::TripleBuffer<ContactSnapshot> snapshots_;
  Eigen::VectorXd du_;              // haptic thread's scratch
  Eigen::VectorXd worker_command_;  // worker's copy of the command
  std::mutex cut_mutex_;            // guards pending_ and cut_dirty_ (never taken by the haptic thread)
  CutSurface pending_, surface_;
  bool cut_dirty_ = false;
  long steps_ = 0;
  std::atomic<long> topology_updates_{0};
  std::atomic<bool> running_{false};
  std::thread worker_;
};

}  // namespace fulcrum::fem
