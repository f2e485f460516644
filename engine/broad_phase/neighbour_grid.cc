#include "sabodem/engine/broad_phase/neighbour_grid.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace sabodem {
namespace {

bool takes_part(const BodyStore& b, std::size_t i) {
  return b.kind[i] != BodyKind::kAnchor;
}

double plane_distance(const Plane& p, const Vec3& x, double& signed_distance) {
  const Vec3 rel = x - p.origin;
  signed_distance = rel.dot(p.normal);
  if (!p.bounded()) return std::abs(signed_distance);
  const double u = rel.dot(p.axis_u);
  const double v = rel.dot(p.axis_v);
  const double du = p.half_u > 0.0 ? std::max(0.0, std::abs(u) - p.half_u) : 0.0;
  const double dv = p.half_v > 0.0 ? std::max(0.0, std::abs(v) - p.half_v) : 0.0;
  return std::sqrt(signed_distance * signed_distance + du * du + dv * dv);
}

// Appends a candidate to the list of the pair's law.
void push_pair(ContactCache& cache, const ContactLawTable& laws, PairKind kind, std::uint32_t a,
               std::uint32_t b, int material_a, int material_b) {
  const std::size_t law = laws.law_index(material_a, material_b);
  const std::uint16_t slot = laws.slot(material_a, material_b);
  for_each_law_index([&](auto l) {
    if (law == decltype(l)::value) cache.set_at<decltype(l)::value>()[kind].push(a, b, slot);
  });
}

}  // namespace

Status NeighbourGrid::build(BodyStore& b, const std::vector<Plane>& planes,
                            const Periodicity& periodic, const ContactLawTable& laws,
                            ContactCache& cache) {
  ++builds_;
  cache.clear();
  const std::size_t n = b.size(), b0 = b.boulder_begin();
  if (n == 0) {
    position_at_build_.clear();
    axis_at_build_.clear();
    return {};
  }

  const double skin = settings_.skin;
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  double max_bound = 0.0;
  std::size_t counted = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!takes_part(b, i)) continue;
    lo = lo.cwiseMin(b.position[i]);
    hi = hi.cwiseMax(b.position[i]);
    max_bound = std::max(max_bound, bounding_radius(b, i));
    ++counted;
  }
  if (counted == 0) {
    position_at_build_ = b.position;
    axis_at_build_ = b.axis;
    return {};
  }
  if (!lo.allFinite() || !hi.allFinite())
    return Error{ErrorCode::kInstability, "non-finite body position in the neighbour search", ""};

  double cs = 2.0 * max_bound + skin;
  if (periodic.periodic()) {
    lo.x() = periodic.origin_x;
    hi.x() = periodic.origin_x + periodic.length_x;
  }
  std::array<long, 3> dim{};
  auto dims_for = [&](double size) {
    for (int k = 0; k < 3; ++k)
      dim[k] = std::max(1L, static_cast<long>((hi[k] - lo[k]) / size) + 1);
    if (periodic.periodic()) dim[0] = static_cast<long>(periodic.length_x / size);
  };
  dims_for(cs);
  // cap the cell count at a few cells per body so that a sparse scene (a few boulders in a long
  // flume) does not allocate a huge empty grid
  const double cap = std::max<double>(4096.0, 4.0 * static_cast<double>(counted));
  double cells = static_cast<double>(dim[0]) * dim[1] * dim[2];
  while (cells > cap) {
    cs *= std::cbrt(cells / cap) * 1.01;
    dims_for(cs);
    cells = static_cast<double>(dim[0]) * dim[1] * dim[2];
  }
  if (periodic.periodic() && dim[0] < 3)
    return Error::invalid("periodic_length_x", "must be at least 3 neighbour cells (" +
                                                   std::to_string(3 * cs) + " m) long, got " +
                                                   std::to_string(periodic.length_x));
  cell_size_ = cs;
  const Vec3 cell_len(periodic.periodic() ? periodic.length_x / dim[0] : cs, cs, cs);

  // cells numbered with x slowest: a run of cells is a slab of the channel
  const std::size_t ncell = static_cast<std::size_t>(dim[0] * dim[1] * dim[2]);
  auto coord = [&](const Vec3& x, int k) {
    long c = static_cast<long>(std::floor((x[k] - lo[k]) / cell_len[k]));
    if (k == 0 && periodic.periodic()) {
      c %= dim[0];
      if (c < 0) c += dim[0];
      return c;
    }
    return std::clamp(c, 0L, dim[k] - 1);
  };
  auto cell_index = [&](long cx, long cy, long cz) {
    return static_cast<std::size_t>((cx * dim[1] + cy) * dim[2] + cz);
  };
  auto cell_of_position = [&](const Vec3& x) {
    return cell_index(coord(x, 0), coord(x, 1), coord(x, 2));
  };

  auto build_cells = [&] {
    cell_of_.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i)
      if (takes_part(b, i))
        cell_of_[i] = static_cast<std::uint32_t>(cell_of_position(b.position[i]));
    cell_start_.assign(ncell + 1, 0);
    for (std::size_t i = 0; i < n; ++i)
      if (takes_part(b, i)) ++cell_start_[cell_of_[i] + 1];
    for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
    sorted_.assign(cell_start_.back(), 0);
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      if (takes_part(b, i)) sorted_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  };
  // Calls f(j) for every body j in the 27 cells around x.
  auto for_each_near = [&](const Vec3& x, auto&& f) {
    const long cx = coord(x, 0), cy = coord(x, 1), cz = coord(x, 2);
    for (long ox = -1; ox <= 1; ++ox) {
      long nx = cx + ox;
      if (periodic.periodic()) {
        nx = (nx + dim[0]) % dim[0];
      } else if (nx < 0 || nx >= dim[0]) {
        continue;
      }
      for (long oy = -1; oy <= 1; ++oy) {
        const long ny = cy + oy;
        if (ny < 0 || ny >= dim[1]) continue;
        for (long oz = -1; oz <= 1; ++oz) {
          const long nz = cz + oz;
          if (nz < 0 || nz >= dim[2]) continue;
          const std::size_t c = cell_index(nx, ny, nz);
          for (std::uint32_t q = cell_start_[c]; q < cell_start_[c + 1]; ++q) f(sorted_[q]);
        }
      }
    }
  };
  auto candidate = [&](std::uint32_t a, std::uint32_t j) {
    if (b.inv_mass[a] == 0.0 && b.inv_mass[j] == 0.0) return false;  // nothing can move
    const Vec3 d = periodic.min_image(b.position[a] - b.position[j]);
    const double reach = bounding_radius(b, a) + bounding_radius(b, j) + skin;
    return d.squaredNorm() < reach * reach;
  };

  build_cells();
  // Sort the boulders: those with a structure element within reach first (the structure's inner
  // set, world/sub_cycler.h: one thread moves them while the others work, so they share no cache
  // line with anybody else's), then by cell. A stable counting sort: equal keys keep their order.
  if (settings_.sort_boulders && n > b0 + 1) {
    std::vector<std::uint8_t> near(n, 0);
    if (b0 > 0)
      for (std::size_t i = b0; i < n; ++i)
        for_each_near(b.position[i], [&](std::uint32_t j) {
          if (j < b0 && candidate(static_cast<std::uint32_t>(i), j)) near[i] = 1;
        });
    const std::size_t keys = ncell + 1;
    key_start_.assign(keys + 1, 0);
    auto key = [&](std::size_t i) { return near[i] ? 0 : cell_of_[i] + 1; };
    for (std::size_t i = b0; i < n; ++i) ++key_start_[key(i) + 1];
    for (std::size_t c = 0; c < keys; ++c) key_start_[c + 1] += key_start_[c];
    order_.assign(n - b0, 0);
    for (std::size_t i = b0; i < n; ++i)
      order_[key_start_[key(i)]++] = static_cast<std::uint32_t>(i);
    bool identity = true;
    for (std::size_t k = 0; k < order_.size() && identity; ++k) identity = order_[k] == b0 + k;
    if (!identity) {
      b.permute_boulders(order_);
      build_cells();
    }
  }
  position_at_build_ = b.position;
  axis_at_build_ = b.axis;

  // Pairs, boulder by boulder in ascending order: with each boulder of a higher index, with the
  // structure's elements, then with the planes. Structure elements meet each other only through
  // connect springs; two cylinders never need a contact.
  for (std::size_t ia = b0; ia < n; ++ia) {
    const auto a = static_cast<std::uint32_t>(ia);
    for_each_near(b.position[a], [&](std::uint32_t j) {
      const bool boulder = j >= b0;
      if (boulder && j <= a) return;  // each boulder pair once, from its lower index
      // the spheres of one grain overlap by design and are held by its bonds, never by contact
      if (boulder && b.grain[a] >= 0 && b.grain[a] == b.grain[j]) return;
      if (!candidate(a, j)) return;
      PairKind kind = PairKind::kBoulderBoulder;
      if (!boulder)
        kind = b.shape[j] == Shape::kCylinder ? PairKind::kBoulderCylinder : PairKind::kBoulderNode;
      push_pair(cache, laws, kind, a, j, b.material[a], b.material[j]);
    });
  }
  for (std::size_t ia = b0; ia < n; ++ia) {
    if (b.shape[ia] != Shape::kSphere || b.inv_mass[ia] == 0.0) continue;
    for (std::size_t k = 0; k < planes.size(); ++k) {
      double s = 0.0;
      const double dist = plane_distance(planes[k], b.position[ia], s);
      if (s > -b.radius[ia] && dist < b.radius[ia] + skin)
        push_pair(cache, laws, PairKind::kBoulderPlane, static_cast<std::uint32_t>(ia),
                  static_cast<std::uint32_t>(k), b.material[ia], planes[k].material);
    }
  }
  cache.for_each_list(PairKind::kBoulderBoulder, [&](auto& l) { l.index_by_first(b0, n); });
  cache.for_each_list(PairKind::kBoulderPlane, [&](auto& l) { l.index_by_first(b0, n); });
  return {};
}

template <class Self, class A>
void NeighbourGrid::visit(Self& self, A& a) {
  a.section("grid");
  a.io(self.position_at_build_, "the grid's reference positions");
  a.io(self.axis_at_build_, "the grid's reference axes");
  a.template io_as<std::uint64_t>(self.builds_, "the grid's build count");
  a.io(self.cell_size_, "the grid's cell size");
}

void NeighbourGrid::save_state(ArchiveWriter& w) const {
  visit(*this, w);
}

Status NeighbourGrid::load_state(ArchiveReader& r) {
  visit(*this, r);
  return r.status();
}

}  // namespace sabodem
