// The threads of one step: the caller and size() - 1 helpers that run the same function, each
// with its own thread index, and meet at barriers inside it. A step lasts tens of microseconds,
// so waiting threads spin briefly before they sleep on the atomic (futex) wait: a condition
// variable's wake-up latency would cost more than the work. When a job has fewer cores than
// threads the spin is wasted, which is why the job manager hands each job a core budget and the
// world never starts more threads than it was given.
//
// The team decides only who runs what; no result depends on the thread count (the work split is
// arranged so that every sum is taken in the same order whatever the split, contact_solver.h).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

namespace sabodem {

// A barrier for a fixed number of threads that spin briefly, then sleep (see above).
class SpinBarrier {
 public:
  explicit SpinBarrier(int parties) : parties_(parties) {}
  void wait();

 private:
  int parties_;
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<std::uint64_t> generation_{0};
};

class WorkerTeam {
 public:
  // `cores`: how many the process may run on; with more threads than that, waiters sleep at
  // once instead of spinning.
  WorkerTeam(int threads, int cores);
  ~WorkerTeam();
  // Cores this process may run on (its affinity mask: taskset, cgroup cpusets, a Slurm task's
  // allocation), at least one: what a job's thread count is cut to.
  static int cores_available();
  WorkerTeam(const WorkerTeam&) = delete;
  WorkerTeam& operator=(const WorkerTeam&) = delete;

  int size() const { return size_; }
  // Runs f(t) on every thread t in [0, size()), t = 0 on the caller; returns when all are done.
  void run(const std::function<void(int)>& f);
  // Called by every thread inside run(): returns once all of them have arrived.
  void barrier() { all_.wait(); }

 private:
  void loop(int t);

  int size_;
  alignas(64) std::atomic<std::uint64_t> started_{0};
  alignas(64) std::atomic<int> running_{0};
  alignas(64) std::atomic<std::uint64_t> done_{0};
  std::atomic<bool> stop_{false};
  SpinBarrier all_;
  const std::function<void(int)>* task_ = nullptr;
  std::vector<std::thread> helpers_;
};

}  // namespace sabodem
