// Checkpoints: a world saved between two steps and loaded into a fresh world built from the same
// case goes on bitwise as the original does (every body column, every load sample), whatever
// the moment of the checkpoint (before the front, at the impact with the structure's inner set
// busy, in the deposit; right after a neighbour rebuild or between two) and whatever the thread
// count of the resumed run (one or two threads, in turn). Saving changes nothing in the run that
// saves. A damaged or foreign checkpoint is refused with a message, never half loaded.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "sabodem/engine/core/state_archive.h"
#include "sabodem/engine/scene/case_builder.h"
#include "sabodem/engine/world/world.h"

namespace sabodem::testing {
namespace {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// Every hot column a step reads or writes.
::testing::AssertionResult same_state(const BodyStore& a, const BodyStore& b) {
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << a.size() << " bodies against " << b.size();
  if (!same_bits(a.position, b.position)) return ::testing::AssertionFailure() << "positions";
  if (!same_bits(a.velocity, b.velocity)) return ::testing::AssertionFailure() << "velocities";
  if (!same_bits(a.angular_velocity, b.angular_velocity))
    return ::testing::AssertionFailure() << "angular velocities";
  if (!same_bits(a.angular_momentum, b.angular_momentum))
    return ::testing::AssertionFailure() << "angular momenta";
  if (!same_bits(a.orientation, b.orientation))
    return ::testing::AssertionFailure() << "orientations";
  if (!same_bits(a.force, b.force)) return ::testing::AssertionFailure() << "forces";
  if (!same_bits(a.id, b.id)) return ::testing::AssertionFailure() << "body order";
  return ::testing::AssertionSuccess();
}

// The load a sample reports, as bits: Eqs. 20-23 and the load cell.
std::vector<double> load_bits(const Sample& s) {
  return {s.time_s,
          s.kinetic_energy_j,
          s.loads.total_n,
          s.loads.contact_n,
          s.loads.shear_n,
          s.loads.load_cell_n,
          s.loads.contact.x(),
          s.loads.support.x(),
          s.loads.max_utilisation,
          static_cast<double>(s.contacts),
          static_cast<double>(s.structure_contacts)};
}

// The small flume with a hung multi-rate dam, the gravel fed through the inlet, water with
// turbulence and an advancing front: every kind of state a checkpoint must carry.
CaseSettings small_case() {
  CaseSettings c = paper_flume_case();
  c.flume.length_m = 1.4;
  c.flume.wall_height_m = 0.4;
  c.dam.upstream_face_x_m = 1.0;
  c.dam.column_elements = 4;
  c.dam.beam_elements = 1;
  c.boulders.count = 60;
  c.boulders.release_distance_m = 0.4;
  c.boulders.initial_velocity_mps = 2.0;
  c.boulders.supply_duration_s = 0.2;
  return c;
}

World& prepared(Result<Scene>& scene, int threads) {
  EXPECT_TRUE(scene.ok()) << (scene.ok() ? "" : scene.error().to_string());
  World& w = *scene->world;
  EXPECT_EQ(w.threads(), threads);
  return w;
}

TEST(CheckpointTest, ResumedRunIsBitwiseTheUninterruptedOne_AtEveryMoment) {
  CaseSettings c = small_case();
  c.numerics.threads = 1;
  auto ref_scene = build_case(c);
  World& ref = prepared(ref_scene, 1);
  ASSERT_GT(ref.time_step().inner_steps, 1) << "multi-rate";
  const std::int64_t end = 24000;  // 0.56 s: the gravel reaches the dam and piles up
  // checkpoints at steps chosen to land before the impact, at it and in the deposit; the rest of
  // the steps say whether a rebuild came just before (both kinds must be covered)
  const std::vector<std::int64_t> at = {1, 977, 8000, 13331, 17000, 21500};
  std::vector<std::string> saved;
  std::vector<std::vector<double>> ref_loads;
  std::vector<bool> after_rebuild;
  std::vector<std::size_t> inner_at;
  std::size_t builds = ref.neighbour_builds();
  for (std::int64_t k = 1; k <= end; ++k) {
    ASSERT_TRUE(ref.step().ok()) << "step " << k;
    const bool rebuilt = ref.neighbour_builds() != builds;
    builds = ref.neighbour_builds();
    if (std::find(at.begin(), at.end(), k) != at.end()) {
      ArchiveWriter wr;
      ref.save_state(wr);
      saved.push_back(wr.take());
      after_rebuild.push_back(rebuilt);
      inner_at.push_back(ref.inner_boulders());
    }
    if (k > at.front()) ref_loads.push_back(load_bits(ref.sample()));
  }
  EXPECT_GT(ref.sample().structure_contacts, 0u) << "the gravel reached the dam";
  EXPECT_GT(*std::max_element(inner_at.begin(), inner_at.end()), 0u)
      << "a checkpoint with boulders in the structure's inner set";
  EXPECT_NE(std::find(after_rebuild.begin(), after_rebuild.end(), false), after_rebuild.end());

  // one and two threads in turn (each sees an early moment, one near the impact, the deposit)
  for (std::size_t m = 0; m < at.size(); ++m) {
    for (int threads : {1 + static_cast<int>(m % 2)}) {
      CaseSettings cr = c;
      cr.numerics.threads = threads;
      auto scene = build_case(cr);
      World& w = prepared(scene, threads);
      ArchiveReader rd(saved[m]);
      const Status st = w.load_state(rd);
      ASSERT_TRUE(st.ok()) << st.error().to_string();
      ASSERT_EQ(w.steps(), at[m]);
      for (std::int64_t k = at[m] + 1; k <= end; ++k) {
        ASSERT_TRUE(w.step().ok());
        ASSERT_EQ(load_bits(w.sample()), ref_loads[static_cast<std::size_t>(k - at.front() - 1)])
            << "checkpoint at step " << at[m] << ", " << threads << " threads: sample at step "
            << k;
      }
      EXPECT_TRUE(same_state(ref.bodies(), w.bodies()))
          << "checkpoint at step " << at[m] << ", " << threads << " threads";
      EXPECT_EQ(ref.time(), w.time());
      EXPECT_EQ(ref.energy_input(), w.energy_input());
      EXPECT_EQ(ref.removed_downstream(), w.removed_downstream());
    }
  }
}

// The same with dumbbell grains: the bonds' stored shear and moment go into the checkpoint, and
// the run resumed on two threads is bitwise the one-thread run that went on.
TEST(CheckpointTest, AResumedRunOfGrainsIsBitwiseTheUninterruptedOne) {
  CaseSettings c = small_case();
  c.boulders.grain = {2, 1.5};
  c.numerics.threads = 1;
  auto ref_scene = build_case(c);
  World& ref = prepared(ref_scene, 1);
  const std::int64_t end = 30000, at = 21000;  // at: the grains are at the dam
  std::string saved;
  for (std::int64_t k = 1; k <= end; ++k) {
    ASSERT_TRUE(ref.step().ok()) << "step " << k;
    if (k == at) {
      ArchiveWriter wr;
      ref.save_state(wr);
      saved = wr.take();
    }
  }
  EXPECT_GT(ref.sample().structure_contacts, 0u) << "the grains reached the dam";
  EXPECT_GT(ref.grain_bonds().size(), 20u);
  CaseSettings cr = c;
  cr.numerics.threads = 2;
  auto scene = build_case(cr);
  World& w = prepared(scene, 2);
  ArchiveReader rd(saved);
  const Status st = w.load_state(rd);
  ASSERT_TRUE(st.ok()) << st.error().to_string();
  for (std::int64_t k = at + 1; k <= end; ++k) ASSERT_TRUE(w.step().ok());
  EXPECT_TRUE(same_state(ref.bodies(), w.bodies()));
  EXPECT_EQ(load_bits(ref.sample()), load_bits(w.sample()));
  EXPECT_EQ(ref.grain_bonds().elastic_energy(), w.grain_bonds().elastic_energy());
}

// A run that saves checkpoints is the run that does not: saving reads, never perturbs.
TEST(CheckpointTest, SavingChangesNothing) {
  CaseSettings c = small_case();
  auto a_scene = build_case(c), b_scene = build_case(c);
  ASSERT_TRUE(a_scene.ok() && b_scene.ok());
  World &a = *a_scene->world, &b = *b_scene->world;
  for (int k = 1; k <= 6000; ++k) {
    ASSERT_TRUE(a.step().ok());
    ASSERT_TRUE(b.step().ok());
    if (k % 500 == 0) {
      ArchiveWriter wr;
      b.save_state(wr);
    }
  }
  EXPECT_TRUE(same_state(a.bodies(), b.bodies()));
}

// Through World::run: the observer is asked for a checkpoint at each multiple of the interval,
// after that step's sample, never at the end.
TEST(CheckpointTest, RunCallsTheObserverAtEachInterval) {
  struct Counter : Observer {
    std::vector<std::int64_t> steps, samples;
    void on_sample(const Sample& s) override { samples.push_back(s.step); }
    void on_checkpoint(const World& w) override {
      steps.push_back(w.steps());
      EXPECT_EQ(samples.back(), w.steps()) << "the step's sample comes first";
    }
  };
  CaseSettings c = small_case();
  auto scene = build_case(c);
  ASSERT_TRUE(scene.ok());
  World& w = *scene->world;
  RunOptions o;
  o.end_time_s = 0.1;
  o.sample_interval_s = w.dt() * 100;
  o.checkpoint_interval_s = w.dt() * 1000;
  Counter obs;
  ASSERT_TRUE(w.run(o, &obs).ok());
  const std::int64_t end = std::llround(o.end_time_s / w.dt());
  ASSERT_EQ(obs.steps.size(), static_cast<std::size_t>((end - 1) / 1000));
  for (std::size_t k = 0; k < obs.steps.size(); ++k)
    EXPECT_EQ(obs.steps[k], 1000 * static_cast<std::int64_t>(k + 1));
}

// A world restored at step 0 does not emit step 0's sample again: its observer had it.
TEST(CheckpointTest, ARunRestoredAtTheStartEmitsNoSecondFirstSample) {
  struct Steps : Observer {
    std::vector<std::int64_t> samples;
    void on_sample(const Sample& s) override { samples.push_back(s.step); }
  };
  CaseSettings c = small_case();
  auto a = build_case(c), b = build_case(c);
  ASSERT_TRUE(a.ok() && b.ok());
  ArchiveWriter wr;
  a->world->save_state(wr);
  ArchiveReader rd(wr.data());
  ASSERT_TRUE(b->world->load_state(rd).ok());
  RunOptions o;
  o.end_time_s = 100 * b->world->dt();
  o.sample_interval_s = 10 * b->world->dt();
  Steps obs;
  ASSERT_TRUE(b->world->run(o, &obs).ok());
  ASSERT_FALSE(obs.samples.empty());
  EXPECT_EQ(obs.samples.front(), 10);
  EXPECT_EQ(obs.samples.size(), 10u);
}

TEST(CheckpointTest, DamagedOrForeignCheckpointsAreRefusedWithAMessage) {
  CaseSettings c = small_case();
  auto scene = build_case(c);
  ASSERT_TRUE(scene.ok());
  World& w = *scene->world;
  for (int k = 0; k < 3000; ++k) ASSERT_TRUE(w.step().ok());
  ArchiveWriter wr;
  w.save_state(wr);
  const std::string bytes = wr.take();

  // cut short at many places: an error naming what was being read, every time
  for (std::size_t cut : {std::size_t{0}, std::size_t{3}, std::size_t{40}, bytes.size() / 3,
                          bytes.size() / 2, bytes.size() - 9, bytes.size() - 1}) {
    auto fresh = build_case(c);
    ASSERT_TRUE(fresh.ok());
    ArchiveReader rd(bytes.data(), cut);
    const Status st = fresh->world->load_state(rd);
    ASSERT_FALSE(st.ok()) << "cut at " << cut;
    EXPECT_EQ(st.error().field, "checkpoint");
    EXPECT_NE(st.error().message.find("checkpoint"), std::string::npos) << st.error().message;
    EXPECT_FALSE(fresh->world->step().ok()) << "a half-loaded world does not step";
  }
  {  // a huge length where a vector's count should be: refused before any allocation
    std::string bad = bytes;
    const std::size_t at = bad.find("bodies") + 6 + 8;  // the tag, then boulder_begin
    const std::uint64_t huge = ~std::uint64_t{0} / 2;
    std::memcpy(&bad[at], &huge, sizeof(huge));
    auto fresh = build_case(c);
    ASSERT_TRUE(fresh.ok());
    ArchiveReader rd(bad);
    const Status st = fresh->world->load_state(rd);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().message.find("ends inside"), std::string::npos) << st.error().message;
  }
  {  // another dam
    CaseSettings other = c;
    other.dam.column_elements = 5;
    auto fresh = build_case(other);
    ASSERT_TRUE(fresh.ok());
    ArchiveReader rd(bytes);
    const Status st = fresh->world->load_state(rd);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().message.find("another case"), std::string::npos) << st.error().message;
  }
  {  // another step (a stiffer contact): the time step differs
    CaseSettings other = c;
    other.contact.boulder_boulder.of<LinearSpringDashpot>().normal_stiffness *= 2.0;
    other.contact.boulder_boulder.of<LinearSpringDashpot>().tangential_stiffness *=
        2.0;  // (the mode that sets the step)
    auto fresh = build_case(other);
    ASSERT_TRUE(fresh.ok());
    ArchiveReader rd(bytes);
    const Status st = fresh->world->load_state(rd);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().message.find("time step"), std::string::npos) << st.error().message;
  }
}

}  // namespace
}  // namespace sabodem::testing
