#include "engine/broad_phase/neighbour_grid.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace sabodem {
namespace {

bool takes_part(const BodyStore& b, std::size_t i) {
  return b.kind[i] != BodyKind::kAnchor;
}

// Contacts exist only where a boulder is involved: structure elements interact with each other
// through connect springs, and two static bodies never need a force.
bool pair_wanted(const BodyStore& b, std::size_t i, std::size_t j) {
  if (b.kind[i] != BodyKind::kBoulder && b.kind[j] != BodyKind::kBoulder) return false;
  if (b.shape[i] == Shape::kCylinder && b.shape[j] == Shape::kCylinder) return false;
  return b.inv_mass[i] > 0.0 || b.inv_mass[j] > 0.0;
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

}  // namespace

bool NeighbourGrid::needs_rebuild(const BodyStore& b, const Periodicity& periodic) const {
  if (position_at_build_.size() != b.size()) return true;
  const double limit = 0.5 * settings_.skin;
  const double limit2 = limit * limit;
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (b.inv_mass[i] == 0.0) continue;
    const Vec3 d = periodic.min_image(b.position[i] - position_at_build_[i]);
    if (b.half_length[i] == 0.0) {
      if (d.squaredNorm() > limit2) return true;
    } else {
      // the far end of a cylinder moves by the centre's motion plus its turn times its half length
      const double moved = d.norm() + b.half_length[i] * (b.axis[i] - axis_at_build_[i]).norm();
      if (moved > limit) return true;
    }
  }
  return false;
}

Status NeighbourGrid::build(const BodyStore& b, const std::vector<Plane>& planes,
                            const Periodicity& periodic, ContactCache& cache) {
  ++builds_;
  const std::size_t n = b.size();
  position_at_build_ = b.position;
  axis_at_build_ = b.axis;
  cache.sphere_sphere.clear();
  cache.sphere_cylinder.clear();
  cache.sphere_plane.clear();
  cache.sphere_node.clear();
  if (n == 0) return {};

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
  if (counted == 0) return {};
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

  const std::size_t ncell = static_cast<std::size_t>(dim[0] * dim[1] * dim[2]);
  cell_of_.assign(n, 0);
  cell_start_.assign(ncell + 1, 0);
  auto coord = [&](const Vec3& x, int k) {
    long c = static_cast<long>(std::floor((x[k] - lo[k]) / cell_len[k]));
    if (k == 0 && periodic.periodic()) {
      c %= dim[0];
      if (c < 0) c += dim[0];
      return c;
    }
    return std::clamp(c, 0L, dim[k] - 1);
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!takes_part(b, i)) continue;
    const long c = coord(b.position[i], 0) +
                   dim[0] * (coord(b.position[i], 1) + dim[1] * coord(b.position[i], 2));
    cell_of_[i] = static_cast<std::uint32_t>(c);
    ++cell_start_[c + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  sorted_.assign(cell_start_.back(), 0);
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      if (takes_part(b, i)) sorted_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  }

  auto consider = [&](std::uint32_t i, std::uint32_t j) {
    if (!pair_wanted(b, i, j)) return;
    const Vec3 d = periodic.min_image(b.position[i] - b.position[j]);
    const double reach = bounding_radius(b, i) + bounding_radius(b, j) + skin;
    if (d.squaredNorm() >= reach * reach) return;
    if (b.shape[i] == Shape::kSphere && b.shape[j] == Shape::kSphere) {
      // boulder pairs apart from boulders meeting the structure's spheres: the two lists write
      // to different bodies, which lets them run on different threads
      if (b.kind[i] != BodyKind::kBoulder) {
        cache.sphere_node.push(j, i);
      } else if (b.kind[j] != BodyKind::kBoulder) {
        cache.sphere_node.push(i, j);
      } else {
        cache.sphere_sphere.push(i, j);
      }
    } else if (b.shape[i] == Shape::kSphere) {
      cache.sphere_cylinder.push(i, j);
    } else {
      cache.sphere_cylinder.push(j, i);
    }
  };

  // half-shell stencil: each unordered pair of neighbouring cells is visited once
  static constexpr int kStencil[13][3] = {
      {1, 0, 0},  {-1, 1, 0}, {0, 1, 0}, {1, 1, 0},  {-1, -1, 1}, {0, -1, 1}, {1, -1, 1},
      {-1, 0, 1}, {0, 0, 1},  {1, 0, 1}, {-1, 1, 1}, {0, 1, 1},   {1, 1, 1}};
  for (long cz = 0; cz < dim[2]; ++cz) {
    for (long cy = 0; cy < dim[1]; ++cy) {
      for (long cx = 0; cx < dim[0]; ++cx) {
        const std::size_t c = static_cast<std::size_t>(cx + dim[0] * (cy + dim[1] * cz));
        const std::uint32_t begin = cell_start_[c], end = cell_start_[c + 1];
        if (begin == end) continue;
        for (std::uint32_t p = begin; p < end; ++p)
          for (std::uint32_t q = p + 1; q < end; ++q) consider(sorted_[p], sorted_[q]);
        for (const auto& o : kStencil) {
          long nx = cx + o[0];
          const long ny = cy + o[1], nz = cz + o[2];
          if (periodic.periodic()) {
            nx = (nx + dim[0]) % dim[0];
          } else if (nx < 0 || nx >= dim[0]) {
            continue;
          }
          if (ny < 0 || ny >= dim[1] || nz < 0 || nz >= dim[2]) continue;
          const std::size_t c2 = static_cast<std::size_t>(nx + dim[0] * (ny + dim[1] * nz));
          const std::uint32_t b2 = cell_start_[c2], e2 = cell_start_[c2 + 1];
          for (std::uint32_t p = begin; p < end; ++p)
            for (std::uint32_t q = b2; q < e2; ++q) consider(sorted_[p], sorted_[q]);
        }
      }
    }
  }

  for (std::size_t i = 0; i < n; ++i) {
    if (b.shape[i] != Shape::kSphere || b.inv_mass[i] == 0.0 || b.kind[i] == BodyKind::kAnchor)
      continue;
    for (std::size_t k = 0; k < planes.size(); ++k) {
      double s = 0.0;
      const double dist = plane_distance(planes[k], b.position[i], s);
      if (s > -b.radius[i] && dist < b.radius[i] + skin)
        cache.sphere_plane.push(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(k));
    }
  }
  return {};
}

}  // namespace sabodem
