#include "sabodem/engine/flow/water_flow.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace sabodem {
namespace {
constexpr double kAlpha0 = 0.8;  // bed velocity / surface velocity in the approach domain
constexpr double kBeta0 = 1.0;   // surface velocity / surface velocity

// The voidage grid's shape, in largest-boulder diameters (water_flow.h says why), and its height:
// the constructor and voidage_grid_cells size it alike.
constexpr double kBinDiameters = 5.0, kLayerDiameters = 0.5;
double grid_height(const FlowSettings& flow, double dam_height) {
  return std::max(1.5 * dam_height, 3.0 * flow.depth_m);
}
constexpr double kChiMax = 3.7;  // Di Felice's chi at high and low Re, its largest
// water_over_deposit: a bin's resting boulders stand this dense in the deposit (random loose
// packing), so a layer at this solid fraction is deposit through its whole thickness
constexpr double kDepositPacking = 0.6;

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
      {!voidage_drag || deposit_drag_factor == 1.0, "flow.deposit_drag_factor",
       "must be 1 with flow.voidage_drag on (the voidage drag replaces it)", deposit_drag_factor},
      {!water_over_deposit || voidage_drag, "flow.water_over_deposit",
       "needs flow.voidage_drag on (the deposit's top comes from its grid)", 1.0},
      {water_viscosity_pa_s > 0.0 && water_viscosity_pa_s <= 100.0, "flow.water_viscosity_pa_s",
       "must be in (0, 100]", water_viscosity_pa_s},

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

double di_felice_exponent(double reynolds) {
  const double lg = std::log10(std::max(reynolds, 1e-12));
  return kChiMax - 0.65 * std::exp(-0.5 * (1.5 - lg) * (1.5 - lg));
}

Seepage seepage_slip(double eps, double area_per_volume, double gradient, double diameter,
                     double drag_coefficient, double density, double viscosity, double gravity) {
  Seepage s;
  if (gradient <= 0.0) return {0.0, di_felice_exponent(0.0)};
  const double resistance = drag_coefficient * area_per_volume;
  if (resistance <= 0.0 || eps <= 0.0) return {1e30, kChiMax};
  // a per unit volume x 1/2 rho C_D eps^(2-chi) s^2 = rho g eps J; chi depends on s through Re
  // only weakly (d chi / d log10 Re <= 0.4), so a few fixed-point passes settle it to 1e-6
  for (int pass = 0; pass < 6; ++pass) {
    s.slip_mps = std::sqrt(2.0 * gravity * std::pow(eps, s.chi - 1.0) * gradient / resistance);
    s.chi = di_felice_exponent(density * eps * s.slip_mps * diameter / viscosity);
  }
  s.slip_mps = std::sqrt(2.0 * gravity * std::pow(eps, s.chi - 1.0) * gradient / resistance);
  return s;
}

double voidage_gentlest_slope_deg(const FlowSettings& flow, double gravity, double boulder_diameter,
                                  double channel_width) {
  const double u = flow.mean_velocity_mps / 0.9;  // the surface velocity (Eq. 11)
  const double r = 0.5 * boulder_diameter;
  const double cell =
      kBinDiameters * boulder_diameter * kLayerDiameters * boulder_diameter * channel_width;
  // a boulder centred in a layer (d / 2 thick) and on a bin's centre puts the most of itself in
  // one bin: the slice |z| <= r / 2, projected area r^2 (sqrt 3 / 2 + pi / 3), volume 11/12 pi r^3
  const double a = r * r * (std::sqrt(3.0) / 2.0 + kPi / 3.0) / cell;
  const double eps = 1.0 - 11.0 / 12.0 * kPi * r * r * r / cell;
  // s^2 = 2 g eps^(chi - 1) J / (C_D a) >= u^2 at chi = 3.7, its smallest
  const double j =
      u * u * flow.drag_coefficient * a / (2.0 * gravity * std::pow(eps, kChiMax - 1.0));
  return std::asin(std::min(1.0, j)) * 180.0 / kPi;
}

double voidage_grid_cells(const FlowSettings& flow, double flume_length, double dam_height,
                          double boulder_diameter) {
  const double bins = std::ceil(flume_length / (kBinDiameters * boulder_diameter)) + 1.0;
  const double layers =
      std::ceil(grid_height(flow, dam_height) / (kLayerDiameters * boulder_diameter));
  return bins * layers;
}

WaterFlow::WaterFlow(FlowSettings settings, FlowGeometry geometry, std::uint64_t seed)
    : s_(settings), g_(geometry), rng_(seed ^ 0x5ab0de3f10eULL) {
  if (s_.voidage_drag) {
    bin_length_ = kBinDiameters * g_.boulder_diameter_m;
    layer_ = kLayerDiameters * g_.boulder_diameter_m;
    // a bin edge on the dam's back face: the deposit in front of the dam and the boulders
    // lodged between its columns are not averaged with the open water behind it (the grid starts
    // at or before the flume's start)
    const double face = g_.has_dam ? g_.dam_face_x_m + g_.dam_depth_m : 0.0;
    face_bin_ = g_.has_dam ? static_cast<int>(std::ceil(face / bin_length_)) : -1;
    grid_x0_ = face - std::max(face_bin_, 0) * bin_length_;
    bins_ = static_cast<int>(std::ceil((g_.length_m - grid_x0_) / bin_length_));
    layers_ = static_cast<int>(std::ceil(grid_height(s_, g_.dam_height_m) / layer_));
    const auto n = static_cast<std::size_t>(bins_) * static_cast<std::size_t>(layers_);
    bin_volume_.assign(n, 0.0);
    bin_area_.assign(n, 0.0);
    bin_momentum_.assign(n, 0.0);
    bin_ratio_.assign(n, 1.0);
    bin_factor_.assign(n, 1.0);
    if (s_.water_over_deposit) deposit_top_.assign(static_cast<std::size_t>(bins_), 0.0);
  }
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
  return velocity_in(depth_at(x), d);
}

double WaterFlow::velocity_in(double h, double d) const {
  d = std::clamp(d, 0.0, h);
  if (h <= s_.depth_m * (1.0 + 1e-12)) return surface_ * (1.0 - 0.2 * d / s_.depth_m);  // Eq. 11
  double u_bar, alpha, beta;
  profile_for(s_.trapping_profile_at_dam_depth ? state_.damming_depth_m : h, u_bar, alpha, beta);
  return d / h * (alpha - beta) * u_bar + beta * u_bar;  // Eq. 18
}

double WaterFlow::deposit_top_at(double x) const {
  if (deposit_top_.empty()) return 0.0;
  int i0;
  double w1;
  if (!bin_weights(x, i0, w1)) return 0.0;
  double top = 0.0;
  for (const auto& [bin, w] : {std::pair{i0, 1.0 - w1}, std::pair{i0 + 1, w1}})
    if (bin >= 0 && bin < bins_) top += w * deposit_top_[static_cast<std::size_t>(bin)];
  return top;
}

double WaterFlow::column_over(double h, double top) const {
  return top > 0.0 ? std::max(h - top, s_.depth_m) : h;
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

void WaterFlow::refresh_voidage(const BodyStore& b) {
  std::fill(bin_volume_.begin(), bin_volume_.end(), 0.0);
  std::fill(bin_area_.begin(), bin_area_.end(), 0.0);
  std::fill(bin_momentum_.begin(), bin_momentum_.end(), 0.0);
  const double top = layers_ * layer_;
  for (std::size_t i = b.boulder_begin(); i < b.size(); ++i) {
    if (b.shape[i] != Shape::kSphere) continue;
    const double x = b.position[i].x(), z = b.position[i].z(), r = b.radius[i];
    if (z - r >= top || !std::isfinite(z)) continue;
    // along the bed: linear weights on the two nearest bin centres (a boulder crossing a bin's
    // end moves its volume over smoothly), not across the dam's face
    int i0;
    double w1;
    if (!bin_weights(x, i0, w1)) continue;
    const int lo = std::max(0, static_cast<int>(std::floor((z - r) / layer_)));
    const int hi = std::min(layers_ - 1, static_cast<int>(std::floor((z + r) / layer_)));
    // normal to the bed: the sphere's volume and projected area in each layer, exactly
    double v_below = submerged_cap_volume(r, lo * layer_ - (z - r));
    double a_below = submerged_cap_area(r, lo * layer_ - (z - r));
    for (int k = lo; k <= hi; ++k) {
      const double cut = (k + 1) * layer_ - (z - r);
      const double v = submerged_cap_volume(r, cut), a = submerged_cap_area(r, cut);
      const double dv = v - v_below, da = a - a_below;
      v_below = v;
      a_below = a;
      for (const auto& [bin, w] : {std::pair{i0, 1.0 - w1}, std::pair{i0 + 1, w1}}) {
        if (bin < 0 || bin >= bins_) continue;
        const auto at = cell_index(bin, k);
        bin_volume_[at] += w * dv;
        bin_area_[at] += w * da;
        bin_momentum_[at] += w * dv * b.velocity[i].x();
      }
    }
  }
  // The water's driving gradient through the deposit: the bed's slope. The water enters the
  // deposit and leaves the dam at the approach depth, so over the deposit and the dam its head
  // falls as the bed does (the rising surface's push on the boulders is in the buoyancy).
  const double gradient = std::max(0.0, g_.down.x());
  const double cell = bin_length_ * layer_ * g_.channel_width_m;
  constexpr double kDensest = 0.7;  // above random close packing: a bin's overlap noise at most
  double densest = 0.0;
  for (int bin = 0; bin < bins_; ++bin) {
    const double xc = grid_x0_ + (bin + 0.5) * bin_length_;
    // the deposit's top, for the water over it: the packed height of the bin's resting layers,
    // before its velocities below use it (a layer of moving boulders is flow, not bed)
    double deposit = 0.0;
    if (!deposit_top_.empty()) {
      for (int k = 0; k < layers_; ++k) {
        const auto at = cell_index(bin, k);
        if (bin_volume_[at] > 0.0 && bin_momentum_[at] / bin_volume_[at] <= s_.capture_speed_mps)
          deposit += layer_ * std::min(1.0, bin_volume_[at] / cell / kDepositPacking);
      }
      deposit_top_[static_cast<std::size_t>(bin)] = deposit;
    }
    const double column = column_over(depth_at(xc), deposit);
    const double surface = deposit + column;
    for (int k = 0; k < layers_; ++k) {
      const auto at = cell_index(bin, k);
      bin_ratio_[at] = 1.0;
      bin_factor_[at] = 1.0;
      if (bin_volume_[at] <= 0.0 || bin_area_[at] <= 0.0) continue;
      densest = std::max(densest, bin_volume_[at] / cell);  // before the cap: overlaps show
      const double phi = std::min(bin_volume_[at] / cell, kDensest), eps = 1.0 - phi;
      const double solid_u = bin_momentum_[at] / bin_volume_[at];
      const double diameter = 1.5 * bin_volume_[at] / bin_area_[at];  // 2r = (3/2) V / A
      const double ud = velocity_in(column, surface - (k + 0.5) * layer_);
      // chi <= 3.7 and eps < 1, so the seepage slip is at least its value at chi = 3.7: a bin
      // open at that bound is open at any chi, and skips the fixed point (most bins do)
      const double area_per_volume = bin_area_[at] / cell;
      const double resistance = s_.drag_coefficient * area_per_volume;
      const bool open = gradient > 0.0 && resistance > 0.0 &&
                        solid_u + std::sqrt(2.0 * g_.gravity * std::pow(eps, kChiMax - 1.0) *
                                            gradient / resistance) >=
                            ud;
      Seepage seep{1e30, kChiMax};
      if (!open)
        seep = seepage_slip(eps, area_per_volume, gradient, diameter, s_.drag_coefficient,
                            s_.water_density_kg_m3, s_.water_viscosity_pa_s, g_.gravity);
      double chi = seep.chi;
      if (solid_u + seep.slip_mps < ud) {
        bin_ratio_[at] = ud > 0.0 ? std::max(0.0, (solid_u + seep.slip_mps) / ud) : 1.0;
      } else {  // the bin is open enough for the paper's water: drag at its own slip
        const double slip = std::abs(ud - solid_u);
        chi = di_felice_exponent(s_.water_density_kg_m3 * eps * slip * diameter /
                                 s_.water_viscosity_pa_s);
      }
      bin_factor_[at] = std::pow(eps, 2.0 - chi);
    }
  }
  state_.densest_solid_fraction = densest;
}

bool WaterFlow::bin_weights(double x, int& i0, double& w1) const {
  const double fx = (x - grid_x0_) / bin_length_ - 0.5;
  if (!(fx > -2.0 && fx < bins_ + 1.0)) return false;  // off the grid (or not a number)
  i0 = static_cast<int>(std::floor(fx));
  w1 = fx - i0;
  // the dam's back face is a wall for the grid: the last half bin before it reads the bin in
  // front of it alone, the first half bin behind it the bin behind it alone
  if (i0 + 1 == face_bin_) w1 = x < grid_x0_ + face_bin_ * bin_length_ ? 0.0 : 1.0;
  return true;
}

void WaterFlow::voidage_at(double x, double z, double& ratio, double& factor) const {
  ratio = 1.0;
  factor = 1.0;
  if (bins_ == 0 || !std::isfinite(z) || z >= layers_ * layer_) return;
  int i0;
  double wx;
  if (!bin_weights(x, i0, wx)) return;
  const double fz = std::max(0.0, z / layer_ - 0.5);
  const int k0 = std::min(static_cast<int>(std::floor(fz)), layers_ - 1);
  const double wz = k0 + 1 < layers_ ? fz - k0 : 0.0;
  double r = 0.0, f = 0.0;
  for (int di = 0; di < 2; ++di)
    for (int dk = 0; dk < 2; ++dk) {
      const double w = (di ? wx : 1.0 - wx) * (dk ? wz : 1.0 - wz);
      const int bin = i0 + di, k = std::min(k0 + dk, layers_ - 1);
      if (bin < 0 || bin >= bins_) {  // off the grid: open water
        r += w;
        f += w;
        continue;
      }
      const auto at = cell_index(bin, k);
      r += w * bin_ratio_[at];
      f += w * bin_factor_[at];
    }
  ratio = r;
  factor = f;
}

void WaterFlow::begin_step(const BodyStore& b, double t, double, std::size_t slots) {
  if (!s_.enabled) return;
  if (t >= next_update_) {
    update(b, t);
    next_update_ = t + s_.update_interval_s;
  }
  if (s_.voidage_drag && t >= next_voidage_) {
    refresh_voidage(b);
    next_voidage_ = t + kRefresh;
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
    // the water's surface, and the free column under it: the paper's local depth over the bed,
    // or with water_over_deposit the column over the deposit's top (the column's bottom velocity
    // goes on down into the deposit, where the voidage drag hinders it)
    const double top = deposit_top_at(x.x());
    const double column = column_over(depth_at(x.x()), top);
    const double h = top + column;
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
    double ud = velocity_in(column, centre_depth);
    double hindered = 1.0;  // Di Felice's eps^(2-chi): 1 in open water
    if (boulder && s_.voidage_drag) {
      double ratio;
      voidage_at(x.x(), x.z(), ratio, hindered);
      ud *= ratio;  // no faster than the seepage through the boulders around it
    }
    Vec3 u(ud, 0.0, 0.0);
    // one draw per boulder: a multi-sphere grain's members share their first member's (ids of
    // first members are ids of the store, so the table covers them)
    const std::uint32_t draw = b.grain[i] >= 0 ? static_cast<std::uint32_t>(b.grain[i]) : b.id[i];
    if (boulder && s_.turbulence && column <= hc && draw < uz_factor_.size())
      (s_.turbulence_along_flow ? u.x() : u.z()) += uz_factor_[draw] * ud;
    const Vec3 rel = u - b.velocity[i];
    // a captured boulder (the same test as Eq. 12's) is shielded by the deposit around it
    const bool in_trap = g_.has_dam && x.x() >= trap_start && x.x() <= trap_end;
    const bool captured = boulder && in_trap && b.velocity[i].x() <= s_.capture_speed_mps;
    const double factor = captured ? s_.deposit_drag_factor : 1.0;
    const Vec3 drag = factor * hindered * half_rho_cd * area * rel.norm() * rel;
    b.force[i] += drag;
    if (s_.buoyancy) {
      // The pressure of open-channel flow is hydrostatic normal to the bed, p = rho g cos(theta)
      // (eta - z), eta the surface: its force on the body is rho g cos(theta) V (-d eta/dx, 0, 1).
      // Along the bed it pushes only where the surface rises (towards the dam); in uniform flow
      // there is none (a still pond's horizontal surface would give the whole -g direction).
      const double lift = rho * volume * g_normal;
      const Vec3 push = s_.buoyancy_against_gravity
                            ? Vec3(-rho * volume * g_.gravity * g_.down)
                            : Vec3(lift * Vec3(-surface_slope_at(x.x()), 0.0, 1.0));
      b.force[i] += push;
      if (boulder) {
        tally.buoyancy += push.z();
        tally.buoyancy_x += push.x();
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

template <class Self, class A>
void WaterFlow::visit(Self& self, A& a) {
  a.section("water flow");
  a.io(self.rng_, "the flow's random state");
  a.io(self.next_update_, "the flow's next update");
  a.io(self.state_, "the flow's state");
  a.io(self.uz_factor_, "the flow's turbulence factors");
  a.io(self.next_voidage_, "the voidage grid's next refresh");
  a.io(self.bin_ratio_, "the voidage grid's velocity ratios");
  a.io(self.bin_factor_, "the voidage grid's drag factors");
  // a case without it keeps its archive's layout
  if (self.s_.water_over_deposit) a.io(self.deposit_top_, "the deposit's top");
}

void WaterFlow::save_state(ArchiveWriter& w) const {
  visit(*this, w);
}

Status WaterFlow::load_state(ArchiveReader& r) {
  visit(*this, r);
  if (r.ok() &&
      (bin_ratio_.size() != bin_volume_.size() || bin_factor_.size() != bin_volume_.size() ||
       (s_.water_over_deposit && deposit_top_.size() != static_cast<std::size_t>(bins_))))
    r.fail(Error::invalid("checkpoint", "the voidage grid's size differs from the case's"));
  return r.status();
}

}  // namespace sabodem
