#include "vibrobed/core/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vibrobed {
namespace {
// Keeps the grid small if a few particles fly far away.
constexpr std::size_t kMaxCellsPerItem = 8;
}  // namespace

void NeighbourList::Build(const ParticleArrays& p, const WallDiscs& walls, const std::vector<double>& wall_z_offset,
                          const std::vector<bool>& body_selected, double wall_radius, double skin) {
  ++builds_;
  BinAndSearch(p, walls, wall_z_offset, body_selected, wall_radius, skin, true, wall_);
}

void NeighbourList::BuildSecondWalls(const ParticleArrays& p, const WallDiscs& walls,
                                     const std::vector<double>& wall_z_offset, const std::vector<bool>& body_selected,
                                     double wall_radius, double skin) {
  ++second_builds_;
  BinAndSearch(p, walls, wall_z_offset, body_selected, wall_radius, skin, false, second_wall_);
}

void NeighbourList::BinAndSearch(const ParticleArrays& p, const WallDiscs& walls,
                                 const std::vector<double>& wall_z_offset, const std::vector<bool>& body_selected,
                                 double wall_radius, double skin, bool mobile_pairs, PairList& wall_out) {
  if (mobile_pairs) mobile_.Clear();
  wall_out.Clear();
  const std::size_t n = p.size();
  if (n == 0) return;

  double max_r = 0.0;
  for (double r : p.radius) max_r = std::max(max_r, r);
  double cell = std::max(2.0 * max_r, max_r + wall_radius) + skin;

  // Items: mobile sub-particles first, then the selected wall discs.
  std::vector<double>& ix = item_x_;
  std::vector<double>& iz = item_z_;
  std::vector<std::int32_t>& wall_index = wall_index_;
  ix.assign(p.x.begin(), p.x.end());
  iz.assign(p.z.begin(), p.z.end());
  wall_index.clear();
  for (std::size_t w = 0; w < walls.size(); ++w) {
    if (!body_selected[walls.body[w]]) continue;
    ix.push_back(walls.x[w]);
    iz.push_back(walls.z[w] + wall_z_offset[walls.body[w]]);
    wall_index.push_back(static_cast<std::int32_t>(w));
  }
  const std::size_t items = ix.size();
  double x0 = std::numeric_limits<double>::infinity(), z0 = x0, x1 = -x0, z1 = -x0;
  for (std::size_t k = 0; k < items; ++k) {
    x0 = std::min(x0, ix[k]);
    x1 = std::max(x1, ix[k]);
    z0 = std::min(z0, iz[k]);
    z1 = std::max(z1, iz[k]);
  }
  if (!std::isfinite(x0) || !std::isfinite(x1) || !std::isfinite(z0) || !std::isfinite(z1)) {
    return;  // a blown-up state: the health check reports it, lists stay empty
  }
  // A far-flung particle must not make the grid huge: bound the cell count first.
  cell = std::max(cell, std::max(x1 - x0, z1 - z0) / (std::sqrt(double(kMaxCellsPerItem * items)) + 1.0));
  auto grid_dims = [&](double h, long& nx, long& nz) {
    nx = static_cast<long>((x1 - x0) / h) + 1;
    nz = static_cast<long>((z1 - z0) / h) + 1;
  };
  long nx, nz;
  grid_dims(cell, nx, nz);
  while (static_cast<std::size_t>(nx * nz) > kMaxCellsPerItem * items + 64) {
    cell *= 2.0;
    grid_dims(cell, nx, nz);
  }
  const double inv_cell = 1.0 / cell;

  // Counting sort of items into cells.
  const std::size_t cells = static_cast<std::size_t>(nx * nz);
  cell_start_.assign(cells + 1, 0);
  item_cell_.resize(items);
  for (std::size_t k = 0; k < items; ++k) {
    const long cx = static_cast<long>((ix[k] - x0) * inv_cell);
    const long cz = static_cast<long>((iz[k] - z0) * inv_cell);
    item_cell_[k] = static_cast<std::int32_t>(cz * nx + cx);
    ++cell_start_[item_cell_[k] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(items);
  {
    std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t k = 0; k < items; ++k) cell_items_[fill[item_cell_[k]]++] = static_cast<std::int32_t>(k);
  }

  for (std::size_t i = 0; i < n; ++i) {
    const long cx = item_cell_[i] % nx, cz = item_cell_[i] / nx;
    for (long dz = -1; dz <= 1; ++dz) {
      const long zz = cz + dz;
      if (zz < 0 || zz >= nz) continue;
      for (long dx = -1; dx <= 1; ++dx) {
        const long xx = cx + dx;
        if (xx < 0 || xx >= nx) continue;
        const std::size_t c = static_cast<std::size_t>(zz * nx + xx);
        for (std::int32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
          const std::size_t k = static_cast<std::size_t>(cell_items_[s]);
          const double ddx = ix[k] - ix[i], ddz = iz[k] - iz[i];
          const double d2 = ddx * ddx + ddz * ddz;
          if (k < n) {
            if (!mobile_pairs || k <= i || p.grain[k] == p.grain[i]) continue;
            const double cut = p.radius[i] + p.radius[k] + skin;
            if (d2 < cut * cut) {
              mobile_.i.push_back(static_cast<std::int32_t>(i));
              mobile_.j.push_back(static_cast<std::int32_t>(k));
            }
          } else {
            const double cut = p.radius[i] + wall_radius + skin;
            if (d2 < cut * cut) {
              wall_out.i.push_back(static_cast<std::int32_t>(i));
              wall_out.j.push_back(wall_index[k - n]);
            }
          }
        }
      }
    }
  }
}

void NeighbourList::BuildBruteForce(const ParticleArrays& p, const WallDiscs& walls,
                                    const std::vector<double>& wall_z_offset, const std::vector<bool>& body_active,
                                    double wall_radius, double skin) {
  ++builds_;
  mobile_.Clear();
  wall_.Clear();
  second_wall_.Clear();
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (p.grain[i] == p.grain[j]) continue;
      const double dx = p.x[j] - p.x[i], dz = p.z[j] - p.z[i];
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (dx * dx + dz * dz < cut * cut) {
        mobile_.i.push_back(static_cast<std::int32_t>(i));
        mobile_.j.push_back(static_cast<std::int32_t>(j));
      }
    }
    for (std::size_t w = 0; w < walls.size(); ++w) {
      if (!body_active[walls.body[w]]) continue;
      const double dx = walls.x[w] - p.x[i], dz = walls.z[w] + wall_z_offset[walls.body[w]] - p.z[i];
      const double cut = p.radius[i] + wall_radius + skin;
      if (dx * dx + dz * dz < cut * cut) {
        wall_.i.push_back(static_cast<std::int32_t>(i));
        wall_.j.push_back(static_cast<std::int32_t>(w));
      }
    }
  }
}

}  // namespace vibrobed
