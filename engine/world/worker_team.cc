#include "sabodem/engine/world/worker_team.h"

#include <algorithm>

#if defined(__linux__)
#include <sched.h>
#endif

namespace sabodem {
namespace {
constexpr int kSpins = 20000;  // ~20-50 us of spinning before sleeping

// Spinning pays only while every thread has a core: with more threads than cores a spinning
// waiter holds the core the thread it waits for needs. The team sets this per process.
std::atomic<int> g_spins{kSpins};

inline void relax_cpu() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Waits until `value` differs from `old`: spin first, then sleep in the kernel.
inline std::uint64_t await_change(std::atomic<std::uint64_t>& value, std::uint64_t old) {
  const int spins = g_spins.load(std::memory_order_relaxed);
  for (int i = 0; i < spins; ++i) {
    const std::uint64_t v = value.load(std::memory_order_acquire);
    if (v != old) return v;
    relax_cpu();
  }
  for (;;) {
    value.wait(old, std::memory_order_acquire);
    const std::uint64_t v = value.load(std::memory_order_acquire);
    if (v != old) return v;
  }
}
}  // namespace

void SpinBarrier::wait() {
  if (parties_ <= 1) return;
  const std::uint64_t generation = generation_.load(std::memory_order_acquire);
  if (arrived_.fetch_add(1, std::memory_order_acq_rel) == parties_ - 1) {
    arrived_.store(0, std::memory_order_relaxed);
    generation_.store(generation + 1, std::memory_order_release);
    generation_.notify_all();
    return;
  }
  await_change(generation_, generation);
}

WorkerTeam::WorkerTeam(int threads, int cores) : size_(threads < 1 ? 1 : threads), all_(size_) {
  // more threads than cores (a study of the thread count; a job never gets more than its budget)
  g_spins.store(cores > 0 && size_ > cores ? 0 : kSpins, std::memory_order_relaxed);
  helpers_.reserve(static_cast<std::size_t>(size_ - 1));
  for (int t = 1; t < size_; ++t) helpers_.emplace_back([this, t] { loop(t); });
}

WorkerTeam::~WorkerTeam() {
  stop_.store(true, std::memory_order_release);
  started_.fetch_add(1, std::memory_order_acq_rel);
  started_.notify_all();
  for (std::thread& h : helpers_) h.join();
}

void WorkerTeam::loop(int t) {
  std::uint64_t seen = 0;
  for (;;) {
    seen = await_change(started_, seen);
    if (stop_.load(std::memory_order_acquire)) return;
    (*task_)(t);
    if (running_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      done_.store(seen, std::memory_order_release);
      done_.notify_one();
    }
  }
}

void WorkerTeam::run(const std::function<void(int)>& f) {
  if (size_ == 1) {
    f(0);
    return;
  }
  task_ = &f;
  running_.store(size_ - 1, std::memory_order_relaxed);
  const std::uint64_t ticket = started_.load(std::memory_order_relaxed) + 1;
  started_.store(ticket, std::memory_order_release);
  started_.notify_all();
  f(0);
  std::uint64_t done = done_.load(std::memory_order_acquire);
  while (done != ticket) done = await_change(done_, done);
}

int WorkerTeam::cores_available() {
#if defined(__linux__)
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
#endif
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace sabodem
