#include "sabodem/engine/scene/frame_builder.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace sabodem {
namespace {

std::string member_field(std::size_t m, const char* name) {
  return "dam.members[" + std::to_string(m) + "]." + name;
}

PipeSection section_of(const FrameMember& fm) {
  PipeSection s;
  s.youngs_modulus = fm.material.youngs_modulus_pa;
  s.shear_modulus = fm.material.shear_modulus_pa;
  s.outer_diameter = fm.outer_diameter_m;
  s.inner_diameter = fm.inner_diameter_m;
  return s;
}

Status validate(const FrameDesc& d) {
  const int nn = static_cast<int>(d.nodes.size());
  for (std::size_t m = 0; m < d.members.size(); ++m) {
    const FrameMember& fm = d.members[m];
    auto node_ok = [&](int k) { return k >= 0 && k < nn; };
    if (!node_ok(fm.from) || !node_ok(fm.to) || fm.from == fm.to)
      return Error::invalid(member_field(m, "nodes"), "must name two distinct existing nodes");
    for (int k : fm.through)
      if (!node_ok(k)) return Error::invalid(member_field(m, "through"), "unknown node");
    if (!(fm.outer_diameter_m > 0.0))
      return Error::invalid(member_field(m, "outer_diameter_m"), "must be > 0");
    if (!(fm.inner_diameter_m >= 0.0 && fm.inner_diameter_m < fm.outer_diameter_m))
      return Error::invalid(member_field(m, "inner_diameter_m"), "must be in [0, outer diameter)");
    if (fm.elements < 1 || fm.elements > 1000)
      return Error::invalid(member_field(m, "elements"),
                            "must be in [1, 1000], got " + std::to_string(fm.elements));
    const FrameMaterial& mat = fm.material;
    if (!(mat.youngs_modulus_pa > 0.0) || !(mat.shear_modulus_pa > 0.0) ||
        !(mat.density_kg_m3 > 0.0) || !(mat.yield_stress_pa >= 0.0))
      return Error::invalid(member_field(m, "material"), "moduli and density must be > 0");
  }
  if (!(d.damping_ratio >= 0.0 && d.damping_ratio <= 1.0))
    return Error::invalid("dam.damping_ratio", "must be in [0, 1]");
  if (!(d.load_cell.stiffness_n_per_m > 0.0))
    return Error::invalid("dam.load_cell.stiffness_n_per_m", "must be > 0");
  if (!(d.load_cell.rotational_stiffness_nm_per_rad > 0.0))
    return Error::invalid("dam.load_cell.rotational_stiffness_nm_per_rad", "must be > 0");
  return {};
}

}  // namespace

Result<FrameReport> build_frame(World& world, const FrameDesc& d) {
  if (Status s = validate(d); !s) return s.error();
  BodyStore& bodies = world.bodies();
  ConnectSprings& springs = world.springs();
  Structure& st = world.structure();
  const std::size_t nn = d.nodes.size();
  FrameReport rep;
  rep.node_body.assign(nn, -1);

  // how each node is used
  std::vector<int> ends(nn, 0);
  std::vector<int> through_by(nn, -1);
  std::vector<double> node_radius(nn, 0.0);
  std::vector<double> node_density(nn, 0.0);
  std::vector<int> node_owner(nn, -1);  // member that reports the joint sphere's loads
  for (std::size_t m = 0; m < d.members.size(); ++m) {
    const FrameMember& fm = d.members[m];
    for (int k : {fm.from, fm.to}) {
      ++ends[k];
      if (0.5 * fm.outer_diameter_m > node_radius[k]) {
        node_radius[k] = 0.5 * fm.outer_diameter_m;
        node_density[k] = fm.material.density_kg_m3;
      }
      const bool column =
          fm.kind == MemberKind::kUpstreamColumn || fm.kind == MemberKind::kDownstreamColumn;
      if (node_owner[k] < 0 || column) node_owner[k] = static_cast<int>(m);
    }
    for (int k : fm.through) {
      if (through_by[k] >= 0)
        return Error::invalid(member_field(m, "through"), "node already has a through member");
      through_by[k] = static_cast<int>(m);
    }
  }

  // a node is a shared, rounded joint for contacts unless it is a support or a free member end
  std::vector<bool> joined(nn, false);
  for (std::size_t k = 0; k < nn; ++k)
    joined[k] = d.nodes[k].support != NodeSupport::kFixed &&
                (ends[k] >= 2 || through_by[k] >= 0 || d.nodes[k].support == NodeSupport::kHung);

  st.members.clear();
  st.load_direction = d.load_direction.normalized();
  st.members.resize(d.members.size());

  // 1. node bodies: anchors for supports, joint spheres where members end together or hang
  auto add_body = [&](const BodyDesc& bd) -> Result<std::uint32_t> { return bodies.add(bd); };
  std::vector<std::int64_t> anchor(nn, -1);
  for (std::size_t k = 0; k < nn; ++k) {
    const FrameNode& node = d.nodes[k];
    const double r = node_radius[k] > 0.0 ? node_radius[k] : 0.0075;
    if (!d.rigid && (node.support == NodeSupport::kFixed || node.support == NodeSupport::kHung)) {
      BodyDesc a;
      a.kind = BodyKind::kAnchor;
      a.position = node.position;
      a.radius = r;
      a.fixed = true;
      auto id = add_body(a);
      if (!id) return id.error();
      anchor[k] = *id;
      ++rep.anchors;
    }
    if (!d.rigid && node.support == NodeSupport::kFixed) {
      rep.node_body[k] = anchor[k];
      continue;
    }
    if (through_by[k] >= 0) {
      if (node.support == NodeSupport::kHung)
        return Error::invalid("dam.nodes[" + std::to_string(k) + "]",
                              "a hung node must be where members end, not on a through member");
      continue;  // filled when the through member's elements exist
    }
    if (ends[k] >= 2 || (!d.rigid && node.support == NodeSupport::kHung)) {
      BodyDesc s;
      s.kind = BodyKind::kStructure;
      s.shape = Shape::kSphere;
      s.fixed = d.rigid;
      s.position = node.position;
      s.radius = r;
      s.density = node_density[k] > 0.0 ? node_density[k] : 7850.0;
      s.material = d.contact_material;
      s.member = node_owner[k];
      auto id = add_body(s);
      if (!id) return id.error();
      bodies.node_start[*id] = static_cast<std::int32_t>(k);
      rep.node_body[k] = *id;
      ++rep.spheres;
      if (node_owner[k] >= 0) st.members[node_owner[k]].elements.push_back(*id);
    }
  }

  // 2. member elements, cut at through nodes
  std::int32_t next_joint = static_cast<std::int32_t>(nn);
  struct End {
    std::uint32_t element;
    int node;
    double half_length;
  };
  std::vector<End> member_ends;  // element ends that meet a node
  std::vector<std::int32_t> member_index_of_end;
  std::vector<std::vector<std::uint32_t>> member_elements(d.members.size());
  for (std::size_t m = 0; m < d.members.size(); ++m) {
    const FrameMember& fm = d.members[m];
    std::vector<int> path{fm.from};
    path.insert(path.end(), fm.through.begin(), fm.through.end());
    path.push_back(fm.to);
    const Vec3 a = d.nodes[fm.from].position, b = d.nodes[fm.to].position;
    const double total = (b - a).norm();
    if (!(total > 0.0)) return Error::invalid(member_field(m, "nodes"), "has zero length");
    const Vec3 dir = (b - a) / total;
    Member& mem = st.members[m];
    mem.name = fm.name.empty() ? "member " + std::to_string(m) : fm.name;
    mem.kind = fm.kind;
    mem.section = section_of(fm);
    mem.yield_stress_pa = fm.material.yield_stress_pa;
    mem.axis = dir;
    const PipeSection sec = section_of(fm);
    int placed = 0;
    for (std::size_t seg = 0; seg + 1 < path.size(); ++seg) {
      const Vec3 p0 = d.nodes[path[seg]].position, p1 = d.nodes[path[seg + 1]].position;
      const double len = (p1 - p0).norm();
      if ((p0 - a).cross(dir).norm() > 1e-9 || (p1 - a).cross(dir).norm() > 1e-9)
        return Error::invalid(member_field(m, "through"), "through nodes must lie on the member");
      const int left = static_cast<int>(path.size()) - 2 - static_cast<int>(seg);
      int n = seg + 2 == path.size()
                  ? fm.elements - placed
                  : std::max(1, static_cast<int>(std::lround(fm.elements * len / total)));
      n = std::max(1, std::min(n, fm.elements - placed - left));
      const double le = len / n;
      for (int e = 0; e < n; ++e) {
        BodyDesc c;
        c.kind = BodyKind::kStructure;
        c.shape = Shape::kCylinder;
        c.position = p0 + dir * (le * (e + 0.5));
        c.orientation = Quat::FromTwoVectors(Vec3::UnitX(), dir);
        c.radius = 0.5 * fm.outer_diameter_m;
        c.inner_radius = 0.5 * fm.inner_diameter_m;
        c.half_length = 0.5 * le;
        c.density = fm.material.density_kg_m3;
        c.material = d.contact_material;
        c.member = static_cast<std::int32_t>(m);
        c.fixed = d.rigid;
        auto id = add_body(c);
        if (!id) return id.error();
        const std::uint32_t el = *id;
        ++rep.cylinders;
        mem.elements.push_back(el);
        // joints: inside the member a fresh joint node; at frame nodes the node's own id
        if (e == 0) {
          const int k = path[seg];
          if (joined[k]) bodies.node_start[el] = k;
          if (seg == 0) member_ends.push_back({el, k, 0.5 * le}), member_index_of_end.push_back(m);
        } else {
          bodies.node_start[el] = bodies.node_end[member_elements[m].back()];
        }
        if (e + 1 < n) {
          bodies.node_end[el] = next_joint++;
        } else {
          const int k = path[seg + 1];
          const bool last = seg + 2 == path.size();
          if (joined[k]) bodies.node_end[el] = k;
          if (!last) rep.node_body[k] = el;  // members ending at a through node join this element
          if (last) member_ends.push_back({el, k, 0.5 * le}), member_index_of_end.push_back(m);
        }
        // spring to the previous element of the member
        if (!d.rigid && !member_elements[m].empty()) {
          const std::uint32_t prev = member_elements[m].back();
          ConnectSpringDesc sd;
          sd.body_a = prev;
          sd.body_b = el;
          sd.point = c.position - dir * (0.5 * le);
          sd.axis = dir;
          // centre distance: half of each neighbour (they may differ across a through node)
          const double dist = bodies.half_length[prev] + 0.5 * le;
          sd.stiffness = sec.spring_over(dist);
          sd.damping_ratio = d.damping_ratio;
          sd.member = static_cast<std::int32_t>(m);
          auto sid = springs.add(bodies, sd);
          if (!sid) return sid.error();
          ++rep.springs;
        }
        member_elements[m].push_back(el);
      }
      placed += n;
    }
  }

  // 3. member ends join their node's body over half an element
  for (std::size_t e = 0; e < member_ends.size(); ++e) {
    const End& end = member_ends[e];
    const std::size_t m = static_cast<std::size_t>(member_index_of_end[e]);
    const std::int64_t nb = rep.node_body[end.node];
    if (d.rigid || nb < 0) continue;  // rigid, or a free end (a flat cap): nothing to join
    if (nb == static_cast<std::int64_t>(end.element)) continue;
    const FrameMember& fm = d.members[m];
    ConnectSpringDesc sd;
    const bool support = bodies.kind[nb] == BodyKind::kAnchor;
    sd.body_a = static_cast<std::uint32_t>(nb);
    sd.body_b = end.element;
    sd.point = d.nodes[end.node].position;
    sd.axis = st.members[m].axis;
    sd.stiffness = section_of(fm).spring_over(end.half_length);
    sd.damping_ratio = d.damping_ratio;
    sd.member = static_cast<std::int32_t>(m);
    sd.role = support ? SpringRole::kSupport : SpringRole::kInternal;
    auto sid = springs.add(bodies, sd);
    if (!sid) return sid.error();
    ++rep.springs;
    if (support) ++rep.support_springs;
  }

  // 4. hung nodes: the load cell joins the trestle anchor to the node's sphere
  for (std::size_t k = 0; k < nn; ++k) {
    if (d.rigid || d.nodes[k].support != NodeSupport::kHung) continue;
    ConnectSpringDesc sd;
    sd.body_a = static_cast<std::uint32_t>(anchor[k]);
    sd.body_b = static_cast<std::uint32_t>(rep.node_body[k]);
    sd.point = d.nodes[k].position;
    sd.axis = Vec3::UnitZ();
    const double kt = d.load_cell.stiffness_n_per_m;
    const double kr = d.load_cell.rotational_stiffness_nm_per_rad;
    sd.stiffness = SpringStiffness::from(Vec3(kt, kt, kt), Vec3(kr, kr, kr));
    sd.damping_ratio = d.damping_ratio;
    sd.role = SpringRole::kLoadCell;
    auto sid = springs.add(bodies, sd);
    if (!sid) return sid.error();
    ++rep.springs;
    ++rep.load_cell_springs;
  }
  return rep;
}

}  // namespace sabodem
