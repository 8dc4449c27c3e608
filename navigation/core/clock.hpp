#pragma once
// The Clock port. Time is seconds (double) on a monotonic axis; no module reads the system clock
// itself. SteadyClock for the vehicle, ManualClock for tests and simulation (advanced explicitly).
// Thread-safety: SteadyClock is stateless; ManualClock is safe to read from any thread while one
// thread advances it.
#include <atomic>
#include <chrono>

namespace bisnav {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now() const = 0;  // s
};

class SteadyClock final : public Clock {
 public:
  double now() const override {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
  }
};

class ManualClock final : public Clock {
 public:
  explicit ManualClock(double start_s = 0.0) : t_(start_s) {}
  double now() const override { return t_.load(std::memory_order_acquire); }
  void set(double t_s) { t_.store(t_s, std::memory_order_release); }
  void advance(double dt_s) { set(now() + dt_s); }

 private:
  std::atomic<double> t_;
};

}  // namespace bisnav
