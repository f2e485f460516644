#include "engine/flow/water_flow.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace sabodem {
namespace {
constexpr double kAlpha0 = 0.8;  // bed velocity / surface velocity in the approach domain
constexpr double kBeta0 = 1.0;   // surface velocity / surface velocity

Status check(bool ok, const char* field, const char* rule, double got) {
  if (ok) return {};
  std::ostringstream os;
  os << rule << ", got " << got;
  return Error::invalid(field, os.str());
}
}  // namespace

Status FlowSettings::validate() const {
  if (!enabled) return {};
  const struct {
    bool ok;
    const char* field;
    const char* rule;
    double got;
  } rules[] = {
      {mean_velocity_mps >= 0.0 && mean_velocity_mps <= 50.0, "flow.mean_velocity_mps",
       "must be in [0, 50]", mean_velocity_mps},
      {depth_m > 0.0 && depth_m <= 100.0, "flow.depth_m", "must be > 0", depth_m},
      {drag_coefficient >= 0.0 && drag_coefficient <= 10.0, "flow.drag_coefficient",
       "must be in [0, 10]", drag_coefficient},
      {water_density_kg_m3 > 0.0 && water_density_kg_m3 < 5000.0, "flow.water_density_kg_m3",
       "must be in (0, 5000)", water_density_kg_m3},
      {trapping_length_m > 0.0 && std::isfinite(trapping_length_m), "flow.trapping_length_m",
       "must be > 0", trapping_length_m},
      {section_coefficient >= 0.0 && std::isfinite(section_coefficient), "flow.section_coefficient",
       "must be >= 0", section_coefficient},
      {column_angle_deg >= 0.0 && column_angle_deg <= 180.0, "flow.column_angle_deg",
       "must be in [0, 180]", column_angle_deg},
      {capture_speed_mps >= 0.0 && std::isfinite(capture_speed_mps), "flow.capture_speed_mps",
       "must be >= 0", capture_speed_mps},
      {update_interval_s > 0.0 && update_interval_s <= 10.0, "flow.update_interval_s",
       "must be in (0, 10]", update_interval_s},
      {deposit_drag_factor >= 0.0 && deposit_drag_factor <= 1.0, "flow.deposit_drag_factor",
       "must be in [0, 1]", deposit_drag_factor},

  };
  for (const auto& r : rules)
    if (Status st = check(r.ok, r.field, r.rule, r.got); !st) return st;
  return {};
}

double submerged_cap_area(double r, double s) {
  s = std::clamp(s, 0.0, 2.0 * r);
  const double a = r - s;  // distance from the centre to the water line (negative: above it)
  return r * r * std::acos(std::clamp(a / r, -1.0, 1.0)) -
         a * std::sqrt(std::max(0.0, r * r - a * a));
}

double submerged_cap_volume(double r, double s) {
  s = std::clamp(s, 0.0, 2.0 * r);
  return kPi * s * s * (3.0 * r - s) / 3.0;
}

WaterFlow::WaterFlow(FlowSettings settings, FlowGeometry geometry, std::uint64_t seed)
    : s_(settings), g_(geometry), rng_(seed ^ 0x5ab0de3f10eULL) {
  // discharge U0 h0 = integral of U (1 - 0.2 d/h0) over the depth = 0.9 U h0
  surface_ = s_.mean_velocity_mps / 0.9;
  state_.dam_depth_m = s_.depth_m;
  state_.damming_depth_m = s_.depth_m;
  state_.mean_velocity_mps = surface_;
  state_.alpha = kAlpha0;
  state_.beta = kBeta0;
  state_.front_x_m = g_.front_start_x_m;
  state_.trapping_start_x_m = g_.dam_face_x_m - s_.trapping_length_m;
}

double WaterFlow::critical_depth() const {
  const double q = s_.depth_m * surface_;  // the paper writes h0 U
  return std::cbrt(q * q / g_.gravity);
}

double WaterFlow::dam_depth_for(double ratio) const {
  const double h0 = s_.depth_m, hh = std::max(g_.dam_height_m, h0);
  if (ratio <= 0.2) return h0;
  if (ratio >= 1.5) return hh;
  return (hh - h0) / 1.3 * (ratio - 0.2) + h0;
}

void WaterFlow::profile_for(double h, double& u_bar, double& alpha, double& beta) const {
  const double r = std::clamp(s_.depth_m / h, 0.0, 1.0);
  u_bar = r * surface_;                                                           // Eq. 13
  const double gamma = (1.0 - r) * (kAlpha0 + kBeta0) / (3.0 + 2.0 * (1.0 - r));  // Eq. 17
  alpha = kAlpha0 + gamma;                                                        // Eq. 15
  beta = kBeta0 - 2.0 * gamma;                                                    // Eq. 16
}

double WaterFlow::front_x(double t) const {
  return s_.advancing_front ? g_.front_start_x_m + s_.mean_velocity_mps * t : 1e300;
}

double WaterFlow::depth_at(double x) const {
  if (!g_.has_dam) return s_.depth_m;
  const double start = state_.trapping_start_x_m;
  const double hs = state_.damming_depth_m;
  if (x <= start) return s_.depth_m;
  if (x < g_.dam_face_x_m)
    return s_.depth_m + (hs - s_.depth_m) * (x - start) / (g_.dam_face_x_m - start);

  if (x <= g_.dam_face_x_m + g_.dam_depth_m) return hs;
  return s_.depth_m;
}

double WaterFlow::surface_slope_at(double x) const {
  if (!g_.has_dam) return 0.0;
  const double start = state_.trapping_start_x_m;
  if (x <= start || x >= g_.dam_face_x_m) return 0.0;
  return (state_.damming_depth_m - s_.depth_m) / (g_.dam_face_x_m - start);
}

double WaterFlow::velocity_at(double x, double d) const {
  const double h = depth_at(x);
  d = std::clamp(d, 0.0, h);
  if (h <= s_.depth_m * (1.0 + 1e-12)) return surface_ * (1.0 - 0.2 * d / s_.depth_m);  // Eq. 11
  double u_bar, alpha, beta;
  profile_for(h, u_bar, alpha, beta);
  return d / h * (alpha - beta) * u_bar + beta * u_bar;  // Eq. 18
}

void WaterFlow::update(const BodyStore& b, double t) {
  state_.front_x_m = front_x(t);
  if (g_.has_dam) {
    // The deposit's upstream end: going upstream from the dam in bins of 5 cm, the first bin with
    // fewer than three slow boulders. The trapping domain covers at least trapping_length_m and
    // reaches that far when the deposit does.
    constexpr double kBin = 0.05;
    constexpr int kBins = 400;
    std::vector<int> slow(kBins, 0);
    for (std::size_t i = b.boulder_begin(); i < b.size(); ++i) {
      const double up = g_.dam_face_x_m - b.position[i].x();
      if (up < 0.0 || b.velocity[i].x() > s_.capture_speed_mps) continue;
      const int k = static_cast<int>(up / kBin);
      if (k < kBins) ++slow[k];
    }
    int tail = 0;
    while (tail < kBins && slow[tail] >= 3) ++tail;
    state_.trapping_start_x_m =
        g_.dam_face_x_m - std::max(s_.trapping_length_m, static_cast<double>(tail) * kBin);
    // Eq. 12: captured boulders' projected area over the flow section
    const double start = state_.trapping_start_x_m;
    const double end = g_.dam_face_x_m + g_.dam_depth_m;
    double area = 0.0;
    std::size_t captured = 0;
    for (std::size_t i = b.boulder_begin(); i < b.size(); ++i) {
      const Vec3& x = b.position[i];
      if (x.x() < start || x.x() > end || b.velocity[i].x() > s_.capture_speed_mps) continue;
      area += kPi * b.radius[i] * b.radius[i];
      ++captured;
    }
    const double a0 = g_.channel_width_m * s_.depth_m;
    state_.captured = captured;
    state_.captured_area_ratio = area / a0;
    state_.dam_depth_m = dam_depth_for(state_.captured_area_ratio);
    // Eq. 14 and the random damming depth
    const double dh = s_.section_coefficient * std::sin(deg_to_rad(s_.column_angle_deg)) *
                      (g_.column_diameter_m / g_.clear_gap_m) * surface_ * surface_ /
                      (2.0 * g_.gravity);
    state_.damming_increment_m = dh;
    const double hp = state_.dam_depth_m;
    state_.damming_depth_m =
        dh > 0.0 ? rng_.truncated_normal(hp + 0.5 * dh, 0.25 * dh, hp, hp + dh) : hp;
    profile_for(state_.damming_depth_m, state_.mean_velocity_mps, state_.alpha, state_.beta);
  }
  // Eq. 19 turbulence, one factor per boulder (by stable id, so reordering cannot change it)
  if (s_.turbulence) {
    std::uint32_t max_id = 0;
    for (std::size_t i = b.boulder_begin(); i < b.size(); ++i) max_id = std::max(max_id, b.id[i]);
    uz_factor_.resize(static_cast<std::size_t>(max_id) + 1, 0.0);
    for (double& f : uz_factor_) f = rng_.truncated_normal(-0.15, 0.3 / 4.0, -0.3, 0.3);
  }
}

void WaterFlow::begin_step(const BodyStore& b, double t, double, std::size_t slots) {
  if (!s_.enabled) return;
  if (t >= next_update_) {
    update(b, t);
    next_update_ = t + s_.update_interval_s;
  }
  tallies_.assign(slots, Tally{});
}

void WaterFlow::end_step() {
  Tally sum;
  for (const Tally& t : tallies_) {
    sum.approach += t.approach;
    sum.trapping += t.trapping;
    sum.captured += t.captured;
    sum.structure += t.structure;
    sum.buoyancy += t.buoyancy;
    sum.buoyancy_x += t.buoyancy_x;
    sum.boulders_x += t.boulders_x;
  }
  state_.drag_approach_n = sum.approach;
  state_.drag_trapping_n = sum.trapping;
  state_.drag_captured_n = sum.captured;
  state_.drag_structure_n = sum.structure;
  state_.buoyancy_n = sum.buoyancy;
  state_.buoyancy_x_n = sum.buoyancy_x;
  state_.drag_boulders_x_n = sum.boulders_x;
}

void WaterFlow::apply(BodyStore& b, double, double, std::size_t begin, std::size_t end,
                      std::size_t slot) {
  if (!s_.enabled) return;
  Tally& tally = tallies_[slot];
  const double rho = s_.water_density_kg_m3;
  const double half_rho_cd = 0.5 * rho * s_.drag_coefficient;
  const double front = state_.front_x_m;
  const double hc = critical_depth();
  const double g_normal = -g_.gravity * g_.down.z();  // g cos(theta), pressing into the bed

  const double trap_start = state_.trapping_start_x_m;
  const double trap_end = g_.dam_face_x_m + g_.dam_depth_m;
  for (std::size_t i = begin; i < end; ++i) {
    if (b.inv_mass[i] == 0.0) continue;
    const bool boulder = b.kind[i] == BodyKind::kBoulder;
    if (!boulder && !s_.drag_on_structure) continue;
    const Vec3& x = b.position[i];
    if (x.x() > front) continue;  // the water has not arrived yet
    const double h = depth_at(x.x());
    const double r = b.radius[i];
    double area = 0.0, volume = 0.0, centre_depth = 0.0;
    if (b.shape[i] == Shape::kSphere) {
      const double wet = h - (x.z() - r);  // how deep the sphere's lowest point is
      if (wet <= 0.0) continue;
      if (wet >= 2.0 * r) {  // under water entirely: most boulders, no trigonometry
        area = kPi * r * r;
        volume = 4.0 / 3.0 * kPi * r * r * r;
      } else {
        area = submerged_cap_area(r, wet);
        volume = submerged_cap_volume(r, wet);
      }
      centre_depth = h - x.z();

    } else {
      // a cylinder element: the wet fraction of its length, projected across the flow
      const Vec3 axis = b.axis[i];
      const double hl = b.half_length[i];
      const double z0 = x.z() - hl * axis.z(), z1 = x.z() + hl * axis.z();
      const double lo = std::min(z0, z1) - r, hi = std::max(z0, z1) + r;
      if (h <= lo) continue;
      const double wet = std::clamp((h - lo) / (hi - lo), 0.0, 1.0);
      const double across = std::sqrt(std::max(0.0, 1.0 - axis.x() * axis.x()));
      area = wet * (2.0 * r * 2.0 * hl * across + kPi * r * r * std::abs(axis.x()));
      volume = wet * kPi * r * r * 2.0 * hl;
      centre_depth = h - x.z();
    }
    double ud = velocity_at(x.x(), centre_depth);
    Vec3 u(ud, 0.0, 0.0);
    if (boulder && s_.turbulence && h <= hc && b.id[i] < uz_factor_.size())
      u.z() = uz_factor_[b.id[i]] * ud;
    const Vec3 rel = u - b.velocity[i];
    // a captured boulder (the same test as Eq. 12's) is shielded by the deposit around it
    const bool in_trap = g_.has_dam && x.x() >= trap_start && x.x() <= trap_end;
    const bool captured = boulder && in_trap && b.velocity[i].x() <= s_.capture_speed_mps;
    const double factor = captured ? s_.deposit_drag_factor : 1.0;
    const Vec3 drag = factor * half_rho_cd * area * rel.norm() * rel;
    b.force[i] += drag;
    if (s_.buoyancy) {
      // The pressure of open-channel flow is hydrostatic normal to the bed, p = rho g cos(theta)
      // (eta - z), eta the surface: its force on the body is rho g cos(theta) V (-d eta/dx, 0, 1).
      // Along the bed it pushes only where the surface rises (towards the dam); in uniform flow
      // there is none (a still pond's horizontal surface would give the whole -g direction).
      const double lift = rho * volume * g_normal;
      b.force[i] += lift * Vec3(-surface_slope_at(x.x()), 0.0, 1.0);
      if (boulder) {
        tally.buoyancy += lift;
        tally.buoyancy_x -= lift * surface_slope_at(x.x());
      }
    }

    if (boulder) tally.boulders_x += drag.x();
    if (!boulder) {
      tally.structure += drag.x();
    } else if (captured) {
      tally.captured += drag.x();
    } else if (in_trap) {
      tally.trapping += drag.x();
    } else {
      tally.approach += drag.x();
    }
  }
}

void WaterFlow::save_state(ArchiveWriter& w) const {
  w.tag("water flow");
  w.put(rng_);
  w.put(next_update_);
  w.put(state_);
  w.put(uz_factor_);
}

Status WaterFlow::load_state(ArchiveReader& r) {
  if (Status s = r.expect("water flow"); !s) return s;
  if (Status s = r.get(rng_, "the flow's random state"); !s) return s;
  if (Status s = r.get(next_update_, "the flow's next update"); !s) return s;
  if (Status s = r.get(state_, "the flow's state"); !s) return s;
  return r.get(uz_factor_, "the flow's turbulence factors");
}

}  // namespace sabodem
