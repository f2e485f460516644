// Two threads for one step: the caller runs one part, a helper thread the other, and run()
// returns when both are done. The parts are the structure and the boulders (world.cc), which
// write to disjoint bodies, so no locks and no reduction are needed and the state after a step
// is bitwise the same whether one thread or two ran it.
//
// A step lasts tens of microseconds, so the helper spins briefly before it sleeps on the atomic
// (futex) wait: a condition variable's wake-up latency would cost more than the work.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>

namespace sabodem {

class StepTeam {
 public:
  StepTeam();
  ~StepTeam();
  StepTeam(const StepTeam&) = delete;
  StepTeam& operator=(const StepTeam&) = delete;

  // Runs `here` on the calling thread and `there` on the helper, and waits for both.
  void run(const std::function<void()>& here, const std::function<void()>& there);

 private:
  void loop();

  std::atomic<std::uint64_t> started_{0};
  std::atomic<std::uint64_t> finished_{0};
  std::atomic<bool> stop_{false};
  const std::function<void()>* task_ = nullptr;
  std::thread helper_;
};

}  // namespace sabodem
