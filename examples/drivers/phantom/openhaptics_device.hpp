// The PHANToM Premium 1.5 through OpenHaptics' HD API, as a `fulcrum::drivers::HapticDevice`.
// Compiled only where OpenHaptics' headers (HD/hd.h) are found (examples/CMakeLists.txt says so when
// they are not). OpenHaptics runs `servo` in its 1 kHz scheduler thread: it reads the stylus
// (millimetres, converted to metres here), publishes the state through a triple buffer, and renders
// the newest commanded force after the limiter (the device's nominal peak and a continuous-force
// budget). The application's `read` and `command` are wait-free. A device error stops the force
// output and is reported by `read` as `kLinkLost`.
//
// Not compiled or tested on this project's machines (no OpenHaptics there): check docs/system.md
// "PHANToM" before the first use with a device.
#pragma once

#include <HD/hd.h>

#include <atomic>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <fulcrum/core/triple_buffer.hpp>
#include <fulcrum/drivers/haptic_device.hpp>

namespace fulcrum::examples::phantom {

class OpenHapticsDevice {
 public:
  // Opens the device by its configured name (Phantom Configuration), enables force output and
  // starts the scheduler at `rate` [Hz]. Throws InvalidInput with OpenHaptics' error text.
  explicit OpenHapticsDevice(const char* name = HD_DEFAULT_DEVICE, double rate = 1000.0,
                             drivers::ForceLimits limits = {})
      : state_(drivers::HapticState{}), force_(Eigen::Vector3d::Zero()), rate_(rate), limiter_(limits, rate) {
    handle_ = hdInitDevice(name);
    check("hdInitDevice");
    hdEnable(HD_FORCE_OUTPUT);
    hdSetSchedulerRate(static_cast<HDulong>(rate));
    callback_ = hdScheduleAsynchronous(&OpenHapticsDevice::servo, this, HD_MAX_SCHEDULER_PRIORITY);
    hdStartScheduler();
    check("hdStartScheduler");
  }
  ~OpenHapticsDevice() {
    hdStopScheduler();
    hdUnschedule(callback_);
    hdDisable(HD_FORCE_OUTPUT);
    hdDisableDevice(handle_);
  }
  OpenHapticsDevice(const OpenHapticsDevice&) = delete;
  OpenHapticsDevice& operator=(const OpenHapticsDevice&) = delete;

  // The newest stylus state (SI units, the device's base frame).
  Status read(drivers::HapticState& s) noexcept {
    s = state_.read();
    return fault_.load(std::memory_order_acquire) ? Status::kLinkLost : Status::kOk;
  }
  // The force to render from the next servo tick on [N] (non-finite: zero).
  Status command(const Eigen::Vector3d& f) noexcept {
    force_.back() = f.allFinite() ? f : Eigen::Vector3d::Zero();
    force_.publish();
    return f.allFinite() ? Status::kOk : Status::kNonFiniteInput;
  }
  [[nodiscard]] double servoRate() const noexcept { return rate_; }

 private:
  void check(const char* what) const {
    const HDErrorInfo e = hdGetError();
    if (HD_DEVICE_ERROR(e))
      throw InvalidInput(std::string("OpenHaptics ") + what, hdGetErrorString(e.errorCode));
  }

  static HDCallbackCode HDCALLBACK servo(void* data) {
    auto* self = static_cast<OpenHapticsDevice*>(data);
    hdBeginFrame(self->handle_);
    HDdouble p[3], v[3], T[16];
    HDint buttons = 0;
    hdGetDoublev(HD_CURRENT_POSITION, p);
    hdGetDoublev(HD_CURRENT_VELOCITY, v);
    hdGetDoublev(HD_CURRENT_TRANSFORM, T);
    hdGetIntegerv(HD_CURRENT_BUTTONS, &buttons);
    drivers::HapticState& s = self->state_.back();
    s.position = 1e-3 * Eigen::Vector3d(p[0], p[1], p[2]);  // mm → m
    s.velocity = 1e-3 * Eigen::Vector3d(v[0], v[1], v[2]);
    const Eigen::Map<const Eigen::Matrix4d> M(T);  // column-major, as OpenHaptics
    s.orientation = Eigen::Quaterniond(Eigen::Matrix3d(M.topLeftCorner<3, 3>())).normalized();
    s.buttons = static_cast<std::uint32_t>(buttons);
    s.time += 1.0 / self->rate_;
    self->state_.publish();
    Eigen::Vector3d f;
    (void)self->limiter_.limit(self->force_.read(), f);  // clamped or zeroed (NaN) as the limiter says: render f
    const HDdouble out[3] = {f.x(), f.y(), f.z()};
    hdSetDoublev(HD_CURRENT_FORCE, out);
    hdEndFrame(self->handle_);
    if (HD_DEVICE_ERROR(hdGetError())) {
      self->fault_.store(true, std::memory_order_release);
      return HD_CALLBACK_DONE;  // OpenHaptics stops rendering; the application sees kLinkLost
    }
    return HD_CALLBACK_CONTINUE;
  }

  HHD handle_ = HD_INVALID_HANDLE;
  HDSchedulerHandle callback_ = 0;
  core::TripleBuffer<drivers::HapticState> state_;
  core::TripleBuffer<Eigen::Vector3d> force_;
  double rate_;
  drivers::ForceLimiter limiter_;
  std::atomic<bool> fault_{false};
};

static_assert(drivers::HapticDevice<OpenHapticsDevice>);

}  // namespace fulcrum::examples::phantom
