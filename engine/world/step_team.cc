#include "engine/world/step_team.h"

namespace sabodem {
namespace {
constexpr int kSpins = 20000;  // ~20-50 us of spinning before sleeping

inline void relax_cpu() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Waits until `value` differs from `old`: spin first, then sleep in the kernel.
inline std::uint64_t await_change(std::atomic<std::uint64_t>& value, std::uint64_t old) {
  for (int i = 0; i < kSpins; ++i) {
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

StepTeam::StepTeam() : helper_([this] { loop(); }) {}

StepTeam::~StepTeam() {
  stop_.store(true, std::memory_order_release);
  started_.fetch_add(1, std::memory_order_acq_rel);
  started_.notify_one();
  helper_.join();
}

void StepTeam::loop() {
  std::uint64_t seen = 0;
  for (;;) {
    seen = await_change(started_, seen);
    if (stop_.load(std::memory_order_acquire)) return;
    (*task_)();
    finished_.store(seen, std::memory_order_release);
    finished_.notify_one();
  }
}

void StepTeam::run(const std::function<void()>& here, const std::function<void()>& there) {
  task_ = &there;
  const std::uint64_t ticket = started_.load(std::memory_order_relaxed) + 1;
  started_.store(ticket, std::memory_order_release);
  started_.notify_one();
  here();
  std::uint64_t done = finished_.load(std::memory_order_acquire);
  while (done != ticket) done = await_change(finished_, done);
}

}  // namespace sabodem
