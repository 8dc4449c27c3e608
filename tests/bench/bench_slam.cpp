// GPF / EKF update cost (issue 4 target: GPF update <= 2 ms p99 with 50 landmarks in view of the
// map). A warmed-up map of 120 landmarks on a grid-free random layout; each iteration predicts a
// small motion and updates with 50 observed landmarks (unknown ids, association included).
// Run: build/bin/bench_slam --benchmark_repetitions=5 --benchmark_report_aggregates_only=false
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <random>

#include "navigation/slam/ekf_slam.hpp"
#include "navigation/slam/gpf.hpp"
#include "navigation/slam/odometry_prediction.hpp"

namespace bisnav {
namespace {

std::vector<Vec2> layout(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-30, 30);
  std::vector<Vec2> out;
  while (static_cast<int>(out.size()) < n) {
    Vec2 p(u(rng), u(rng));
    bool ok = true;
    for (const auto& q : out) ok = ok && (p - q).norm() > 2.0;
    if (ok) out.push_back(p);
  }
  return out;
}

std::vector<LandmarkObservation> observe(const std::vector<Vec2>& lms, const Pose2& pose, std::size_t k, std::mt19937& rng) {
  std::normal_distribution<double> n(0, 0.02);
  std::vector<std::pair<double, std::size_t>> near;
  for (std::size_t i = 0; i < lms.size(); ++i) near.emplace_back((lms[i] - pose.translation()).norm(), i);
  std::sort(near.begin(), near.end());
  std::vector<LandmarkObservation> z;
  for (std::size_t q = 0; q < std::min(k, near.size()); ++q) {
    const Vec2 v = pose.inverse() * lms[near[q].second];
    z.push_back({v + Vec2(n(rng), n(rng)), Eigen::Matrix2d::Identity() * 4e-4, -1});
  }
  std::shuffle(z.begin(), z.end(), rng);
  return z;
}

double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// Every update is timed on its own (thread CPU time, and wall time which on a shared machine also
// contains waiting for a core); the p50/p99 of those are reported as counters (ms).
void runUpdate(benchmark::State& state, SlamFilterType type, const SlamOptions& options = {}) {
  const auto lms = layout(120, 3);
  std::mt19937 rng(5);
  auto slam = makeLandmarkSlam(type, options);
  slam->reset({});
  // Warm-up: map everything from a few positions.
  Pose2 truth;
  for (int k = 0; k < 40; ++k) {
    const Pose2 d{0.3, 0.0, 0.02};
    truth = truth * d;
    slam->predict(d, odometryCovariance(d, OdometryNoise{}));
    slam->update(observe(lms, truth, static_cast<std::size_t>(state.range(0)), rng));
  }
  std::vector<double> cpu_ms, wall_ms;
  for (auto _ : state) {
    state.PauseTiming();
    const Pose2 d{0.14, 0.0, 0.01};
    truth = truth * d;
    auto z = observe(lms, truth, static_cast<std::size_t>(state.range(0)), rng);
    slam->predict(d, odometryCovariance(d, OdometryNoise{}));
    state.ResumeTiming();
    const double c0 = threadCpuMs();
    const auto w0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(slam->update(z));
    wall_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count());
    cpu_ms.push_back(threadCpuMs() - c0);
  }
  state.counters["map_landmarks"] = static_cast<double>(slam->map().landmarks.size());
  state.counters["cpu_ms_p50"] = percentile(cpu_ms, 0.50);
  state.counters["cpu_ms_p99"] = percentile(cpu_ms, 0.99);
  state.counters["wall_ms_p99"] = percentile(wall_ms, 0.99);
}

void BM_GpfUpdate(benchmark::State& s) { runUpdate(s, SlamFilterType::kGpf); }
void BM_EkfUpdate(benchmark::State& s) { runUpdate(s, SlamFilterType::kEkf); }
// The optional whole-map Gauss-Newton iteration per update (SlamOptions::global_iterations, off by
// default), for its cost.
void BM_GpfUpdateGlobal1(benchmark::State& s) {
  SlamOptions o;
  o.global_iterations = 1;
  runUpdate(s, SlamFilterType::kGpf, o);
}
BENCHMARK(BM_GpfUpdateGlobal1)->Arg(50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GpfUpdate)->Arg(10)->Arg(50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EkfUpdate)->Arg(10)->Arg(50)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bisnav

BENCHMARK_MAIN();
