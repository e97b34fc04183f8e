// fulcrum-phantom-check: the first thing to run on a PHANToM (docs/system.md): opens the device,
// prints the stylus position at 10 Hz for 5 s while rendering a soft 100 N/m spring towards where
// the stylus started (≤ 1 N), then releases it. Built only where OpenHaptics' headers are found.
#include <chrono>
#include <cstdio>
#include <thread>

#include "expect_ok.hpp"
#include "openhaptics_device.hpp"

int main() {
  try {
    fulcrum::examples::phantom::OpenHapticsDevice dev;
    fulcrum::drivers::HapticState s;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    fulcrum::examples::expectOk(dev.read(s), "dev.read");
    const Eigen::Vector3d home = s.position;
    for (int i = 0; i < 500; ++i) {
      if (dev.read(s) != fulcrum::Status::kOk) {
        std::printf("device fault\n");
        return 1;
      }
      Eigen::Vector3d f = 100.0 * (home - s.position);
      if (f.norm() > 1.0) f.normalize();
      (void)dev.command(f);  // f is finite (from a finite position): kOk
      if (i % 10 == 0)
        std::printf("%6.3f s: p = (%7.1f, %7.1f, %7.1f) mm, buttons %u\n", s.time, 1e3 * s.position.x(),
                    1e3 * s.position.y(), 1e3 * s.position.z(), s.buttons);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    (void)dev.command(Eigen::Vector3d::Zero());  // zero force cannot be refused
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fulcrum-phantom-check: %s\n", e.what());
    return 2;
  }
}
