// The contact law as an extension point. The pair loops (contact_solver), the contact cache, the
// time step, the energy budget, the checkpoints and the case mapping are templates over a law
// type; nothing outside a law's own file pair knows its formulas or its parameters. A law is a
// struct with:
//
//   static constexpr const char* kName = "...";  // its name in case files (ContactLaw.law)
//   struct Inputs {...};         // what a case gives per material pair, with the defaults
//   static std::span<const LawField<Inputs>> fields();  // each input: its case field, unit,
//                                // range, meaning (the case mapping, the range checks, the
//                                // schema and the field reference read them)
//   static std::vector<Error> check(const Inputs&, const LawContext&, const std::string& prefix);
//                                // what the ranges cannot say (relations, derived values)
//   using Params = ...;          // the pair's constants the kernels read (from the inputs)
//   static Params params(const Inputs&, const LawContext&);
//   struct History {...};        // per-pair state carried from step to step; value-initialised =
//                                // a fresh contact; `flipped()` = the same state seen from the
//                                // other body (pairs may come back in the other order)
//   struct Coefficients {...};   // per-pair constants set at each neighbour rebuild (dashpots
//                                // from the pair's masses), so a step does no square roots for
//                                // them
//   static Coefficients coefficients(const Params&, const PairInertia&);
//   static ContactResponse respond(const Params&, const Coefficients&, const ContactKinematics&,
//                                  double dt, History&);        // force, updates the history
//   static double elastic_energy(const Params&, const Coefficients&, double overlap,
//                                const History&);               // stored now [J]
//   static CriticalStep critical_step(const Params&, const PairInertia&);  // its stiffest mode
//
// A new law is its file pair and one line in contact_laws.h (docs/contact-law.md, "How to add a
// law"). Pairs are bucketed by law at each rebuild, so every loop runs one law's kernel with no
// per-pair dispatch.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "sabodem/engine/contact/contact_onset.h"
#include "sabodem/engine/core/field_range.h"
#include "sabodem/engine/core/math.h"
#include "sabodem/engine/core/result.h"
#include "sabodem/engine/core/stability.h"

namespace sabodem {

// Relative motion of one touching pair, as the narrow phase and the bodies give it.
struct ContactKinematics {
  Vec3 normal;            // unit, from body b towards body a
  double overlap;         // > 0 when touching [m]
  Vec3 velocity;          // velocity of a relative to b at the contact point
  Vec3 angular_velocity;  // omega_a - omega_b (rolling resistance only)
};

struct ContactResponse {
  Vec3 force = Vec3::Zero();           // on body a (b gets the opposite) at the contact point
  Vec3 rolling_torque = Vec3::Zero();  // on body a (b gets the opposite)
  double normal_force = 0.0;           // >= 0
  // The largest instantaneous normal force of the law over the step (ContactOnset::kExact: the
  // law's own force along the step's exact motion, touch and peak inside the step included; the
  // force applied, `normal_force`, is the step's impulse over dt). Otherwise `normal_force`.
  double peak_normal_force = 0.0;
  bool sliding = false;
};

// What a pair's dynamics depend on besides the law: masses, inertias and radii.
struct PairInertia {
  double m_eff = 0.0;         // 1/(1/m_a + 1/m_b), m_a against a wall or fixed body
  double inv_mass_sum = 0.0;  // 1/m_a + 1/m_b: the normal mode (w^2 = k * this)
  double rotation_sum = 0.0;  // sum of 1/m + l^2/I: the tangential mode with the turning
  double i_eff = 0.0;         // rolling inertia, 1/(1/I_a + 1/I_b)
  double r_eff = 0.0;         // R_a R_b / (R_a + R_b), R_a against a wall
};

// The explicit (central-difference) stability limit a law's stiffest mode sets, and which mode.
struct CriticalStep {
  double dt_s = 0.0;
  const char* mode = "";  // "normal", "tangential", ...
};

// The slip-and-turn mode of a stuck contact that also has a rolling spring. The slip of the
// contact point x and the pair's relative turn theta form one system: the tangential spring k_s
// on x + l theta, the rolling spring k_r on theta, over the pair's mass (1/inv_mass_sum) and
// turning inertia (the rest of rotation_sum, and i_eff for the rolling spring). Its top mode is
// stiffer than the tangential mode alone: 26 % in frequency for a sphere on a wall at the
// rolling_stiffness_factor 1 (Stability.TheRollingSpringJoins...). The dashpots (c_s on the slip,
// c_r on the turn) are not proportional to the springs, so the limit is the exact two-mode one
// (core/stability.h). Exact for a sphere on a wall; for two bodies the pair's sums stand for the
// two turns.
inline double slip_and_roll_critical_step(double k_s, double c_s, double k_r, double c_r,
                                          const PairInertia& m) {
  const double a = k_s * m.inv_mass_sum;                     // K_s / m
  const double c = k_s * (m.rotation_sum - m.inv_mass_sum);  // K_s l^2 / I
  const double roll = m.i_eff > 0.0 ? k_r / m.i_eff : 0.0;
  const double ac = std::sqrt(a * c);
  Mat2 k, damping;
  k << a, ac, ac, c + roll;
  damping << a, ac, ac, c;
  damping *= k_s > 0.0 ? c_s / k_s : 0.0;
  if (m.i_eff > 0.0) damping(1, 1) += c_r / m.i_eff;
  return central_difference_critical_step(k, damping);
}

// The explicit limit of a linear tangential spring k_s whose dashpot is sized on the pair's mass
// (c_s = 2 h_s sqrt(m_eff k_s), m_eff = 1 / inv_mass_sum) while the mode slips and turns the
// bodies (1 / m_t = rotation_sum): the dashpot damps the mode with h_s sqrt(m_eff / m_t), 1.87
// h_s for spheres. With h_s alone the limit read 58 % high at h_s = 0.8
// (Stability.TheTangentialModesLimit...).
inline double tangential_critical_step(double k_s, double h_s, const PairInertia& m) {
  const double wt = std::sqrt(k_s * m.rotation_sum);
  const double ht = m.inv_mass_sum > 0.0 ? h_s * std::sqrt(m.rotation_sum / m.inv_mass_sum) : h_s;
  return central_difference_critical_step(wt, ht);
}

// What a law reads of the rest of the case besides its own inputs.
struct LawContext {
  ContactOnset onset = ContactOnset::kStep;  // numerics.contact_onset
};

// One input of a law as a case states it: the ContactLaw field it is read from, its unit, the
// range the law holds it to, one line of meaning, and where it sits in the law's Inputs. `absent`
// is the value that stands for "not given" (the other body's modulus: the boulder's): it is
// outside the range, never checked, and never written back into a case.
template <class Inputs>
struct LawField {
  const char* name;  // "normal_stiffness_n_per_m"
  const char* unit;  // "N/m"; "1" for a pure number
  FieldRange range;
  const char* doc;
  double Inputs::*member;
  double absent = std::numeric_limits<double>::quiet_NaN();
  const char* rule = nullptr;  // said instead of the range's words when it fails
  bool is_absent(double v) const { return !std::isnan(absent) && v == absent; }
};

// Every input of law L outside its range, each named prefix + its field, then (when the ranges
// hold) what the law's own check finds: all problems, not the first.
template <class L>
std::vector<Error> check_law_inputs(const typename L::Inputs& in, const LawContext& ctx,
                                    const std::string& prefix) {
  std::vector<Error> out;
  for (const auto& f : L::fields()) {
    const double v = in.*f.member;
    if (f.is_absent(v) || f.range.contains(v)) continue;
    out.push_back(Error::invalid(prefix + f.name, std::string(f.rule ? f.rule : f.range.rule()) +
                                                      ", got " + FieldRange::number(v)));
  }
  if (out.empty()) out = L::check(in, ctx, prefix);
  return out;
}

}  // namespace sabodem
