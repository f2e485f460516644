// Wall time per step stage, so that benchmarks can print where the time goes.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>

namespace sabodem {

// The step's stages as the calling thread sees them (wall time, so a stage's share is its share
// of the step's critical path): neighbours (rebuilds), forces (body forces and the boulders'
// contacts), structure (the frame's inner loop), integrate (the other boulders, and waiting for
// the threads that integrate them), observe (checks, samples, snapshots).
enum class Stage : std::uint8_t { kNeighbours, kForces, kStructure, kIntegrate, kObserve, kCount };
const char* to_string(Stage s);

class StageProfile {
 public:
  void add(Stage s, double seconds) { seconds_[static_cast<int>(s)] += seconds; }
  double seconds(Stage s) const { return seconds_[static_cast<int>(s)]; }
  double total() const;
  void reset() { seconds_.fill(0.0); }

  class Scope {
   public:
    Scope(StageProfile& p, Stage s) : p_(p), s_(s), t0_(std::chrono::steady_clock::now()) {}
    ~Scope() {
      p_.add(s_, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count());
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    StageProfile& p_;
    Stage s_;
    std::chrono::steady_clock::time_point t0_;
  };

 private:
  std::array<double, static_cast<int>(Stage::kCount)> seconds_{};
};

}  // namespace sabodem
