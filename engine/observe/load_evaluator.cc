#include "sabodem/engine/observe/load_evaluator.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "sabodem/engine/observe/element_load.h"

namespace sabodem {

void LoadEvaluator::prepare(const Structure& st, const ConnectSprings& sp, const BodyStore& b,
                            const Vec3& gravity) {
  member_springs_.assign(st.members.size(), {});
  member_own_.assign(st.members.size(), {});
  member_weight_.assign(st.members.size(), Vec3::Zero());
  weight_.setZero();
  for (std::size_t m = 0; m < st.members.size(); ++m)
    for (std::uint32_t e : st.members[m].elements)
      if (e < b.size()) member_weight_[m] += b.mass[e] * gravity;
  for (const Vec3& w : member_weight_) weight_ += w;
  has_support_ = has_load_cell_ = false;
  load_cell_springs_.clear();
  for (std::size_t s = 0; s < sp.size(); ++s) {
    has_support_ |= sp.role[s] == SpringRole::kSupport;
    has_load_cell_ |= sp.role[s] == SpringRole::kLoadCell;
    if (sp.role[s] == SpringRole::kLoadCell)
      load_cell_springs_.push_back(static_cast<std::uint32_t>(s));
  }
  std::unordered_map<std::uint32_t, std::uint32_t> member_of;
  for (std::uint32_t m = 0; m < st.members.size(); ++m)
    for (std::uint32_t e : st.members[m].elements) member_of[e] = m;
  for (std::uint32_t s = 0; s < sp.size(); ++s) {
    if (auto it = member_of.find(sp.a[s]); it != member_of.end())
      member_springs_[it->second].push_back({s, sp.a[s], -1.0});
    if (auto it = member_of.find(sp.b[s]); it != member_of.end())
      member_springs_[it->second].push_back({s, sp.b[s], +1.0});
    if (sp.member[s] >= 0 && static_cast<std::size_t>(sp.member[s]) < st.members.size())
      member_own_[sp.member[s]].push_back(s);
  }
}

void LoadEvaluator::evaluate(const Structure& st, const BodyStore& b, const ConnectSprings& sp,
                             const std::vector<Vec3>& contact, StructureLoads& out) const {
  const Vec3& dir = st.load_direction;
  out.members.assign(st.members.size(), MemberLoad{});
  out.contact.setZero();
  out.support.setZero();
  out.load_cell.setZero();
  out.shear_n = 0.0;
  out.max_utilisation = 0.0;
  for (std::size_t m = 0; m < st.members.size(); ++m) {
    const Member& mem = st.members[m];
    MemberLoad& ml = out.members[m];
    for (std::uint32_t e : mem.elements)
      if (e < contact.size()) ml.contact += contact[e];
    if (m < member_springs_.size()) {
      for (const Incidence& in : member_springs_[m]) {
        const Vec3 f = in.sign * sp.force[in.spring];  // spring force on the element
        // the element's own axis: cylinders carry it, a spherical element takes the spring's
        const Vec3 axis = b.shape[in.element] == Shape::kCylinder ? b.axis[in.element]
                                                                  : sp.frame[in.spring].col(0);
        const Vec3 along = axis * axis.dot(f);
        // the element is in equilibrium with its loads: the load it carries is minus the net
        // spring force, split into the part across (Eq. 21) and along (Eq. 22) its axis
        ml.axial -= along;
        ml.shear -= f - along;
      }
    }
    if (m < member_own_.size()) {
      for (std::uint32_t s : member_own_[m]) {
        const Vec3& lf = sp.local_force[s];
        const Vec3& lm = sp.local_moment[s];
        const double moment = std::hypot(lm.y(), lm.z());
        const double axial = std::abs(lf.x());
        ml.max_moment_nm = std::max(ml.max_moment_nm, moment);
        ml.max_axial_n = std::max(ml.max_axial_n, axial);
        // the element pictures (element_load.h) take the same formula
        ml.max_stress_pa =
            std::max(ml.max_stress_pa, section_stress(mem.section, axial, moment).max_pa);
      }
    }
    if (mem.yield_stress_pa > 0.0) ml.utilisation = ml.max_stress_pa / mem.yield_stress_pa;
    out.max_utilisation = std::max(out.max_utilisation, ml.utilisation);
    out.contact += ml.contact;
    out.shear_n += ml.shear.dot(dir);
  }
  for (std::size_t s = 0; s < sp.size(); ++s) {
    // the support carries what it holds back: minus the spring's force on the structure
    if (sp.role[s] == SpringRole::kSupport) out.support -= sp.force[s];
    if (sp.role[s] == SpringRole::kLoadCell) out.load_cell -= sp.force[s];
  }
  // tare: the supports hold the weight; take it from whichever kind carries the structure
  if (has_load_cell_ && !has_support_) {
    out.load_cell -= weight_;
  } else if (has_support_ && !has_load_cell_) {
    out.support -= weight_;
  }
  out.contact_n = out.contact.dot(dir);
  out.support_n = out.support.dot(dir);
  out.load_cell_n = out.load_cell.dot(dir);
  out.total_n = out.support_n + out.load_cell_n;
  if (has_support_ && has_load_cell_) out.total_n -= weight_.dot(dir);
}

double LoadEvaluator::load_cell_n(const Structure& st, const ConnectSprings& sp) const {
  // as evaluate() takes it: minus the springs' force on the structure, tared when the load cell
  // alone carries the dam
  Vec3 f = Vec3::Zero();
  for (std::uint32_t s : load_cell_springs_) f -= sp.force[s];
  if (has_load_cell_ && !has_support_) f -= weight_;
  return f.dot(st.load_direction);
}

}  // namespace sabodem
