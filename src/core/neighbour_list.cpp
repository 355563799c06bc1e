#include "vibrobed/core/neighbour_list.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "simd.hpp"

namespace vibrobed {
namespace {
// Keeps the grid small if a few particles fly far away.
constexpr std::size_t kMaxCellsPerItem = 8;
// Cells are a hair larger than the largest cut-off, so rounding in the cell
// index can never separate two particles within reach by more than one cell.
constexpr double kCellMargin = 1.0 + 1e-9;
constexpr int kMaxBodies = 256;  // WallDiscs::body is a byte

struct Hasher {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  void Mix(std::uint64_t v) {
    h ^= v;
    h *= 0x100000001b3ULL;
    h ^= h >> 29;
  }
  void Mix(double v) { Mix(std::bit_cast<std::uint64_t>(v)); }
};

// Smallest and largest value (a NaN makes both NaN, so the caller sees a
// non-finite state). Two lanes, two accumulators: no serial min/max chain.
void Bounds(std::size_t n, const double* __restrict v, double& lo, double& hi) {
  const double inf = std::numeric_limits<double>::infinity();
  V2 mn[2] = {V2{inf, inf}, V2{inf, inf}}, mx[2] = {V2{-inf, -inf}, V2{-inf, -inf}};
  V2 bad = {0.0, 0.0};
  const std::size_t blocked = n - n % 4;
  for (std::size_t i = 0; i < blocked; i += 4) {
    for (std::size_t l = 0; l < 2; ++l) {
      const V2 a = V2{v[i + 2 * l], v[i + 2 * l + 1]};
      mn[l] = a < mn[l] ? a : mn[l];
      mx[l] = a > mx[l] ? a : mx[l];
      bad += a - a;  // NaN (or an infinity) poisons the sum
    }
  }
  lo = std::min(std::min(mn[0][0], mn[0][1]), std::min(mn[1][0], mn[1][1]));
  hi = std::max(std::max(mx[0][0], mx[0][1]), std::max(mx[1][0], mx[1][1]));
  double poison = bad[0] + bad[1];
  for (std::size_t i = blocked; i < n; ++i) {
    lo = std::min(lo, v[i]);
    hi = std::max(hi, v[i]);
    poison += v[i] - v[i];
  }
  if (poison != 0.0 || !(poison == poison)) lo = hi = std::numeric_limits<double>::quiet_NaN();
}

// Stable counting sort of pairs by class into `out` (class_begin filled).
void GroupByClass(const std::int32_t* ci, const std::int32_t* cj, const std::uint8_t* cls, std::size_t count,
                  int classes, PairList& out) {
  out.i.resize(count);
  out.j.resize(count);
  std::array<std::size_t, PairList::kMaxClasses + 1> start{};
  if (classes == 1) {  // one class: a plain copy
    start.fill(count);
    start[0] = 0;
    out.class_begin = start;
    std::copy(ci, ci + count, out.i.begin());
    std::copy(cj, cj + count, out.j.begin());
    return;
  }
  for (std::size_t q = 0; q < count; ++q) ++start[cls[q] + 1];
  for (int c = 0; c < PairList::kMaxClasses; ++c) start[c + 1] += start[c];
  out.class_begin = start;
  std::array<std::size_t, PairList::kMaxClasses + 1> fill = start;
  for (std::size_t q = 0; q < count; ++q) {
    const std::size_t at = fill[cls[q]]++;
    out.i[at] = ci[q];
    out.j[at] = cj[q];
  }
}
}  // namespace

void NeighbourList::Build(const ParticleArrays& p, const WallDiscs& walls, const std::vector<double>& wall_z_offset,
                          const std::vector<bool>& body_selected, double wall_radius, double skin) {
  BuildMobile(p, skin);
  SearchWalls(p, walls, wall_z_offset, body_selected, wall_radius, skin, first_grid_, wall_);
}

void NeighbourList::BuildWalls(const ParticleArrays& p, const WallDiscs& walls,
                               const std::vector<double>& wall_z_offset, const std::vector<bool>& body_selected,
                               double wall_radius, double skin) {
  ++wall_builds_;
  SearchWalls(p, walls, wall_z_offset, body_selected, wall_radius, skin, first_grid_, wall_);
}

void NeighbourList::BuildSecondWalls(const ParticleArrays& p, const WallDiscs& walls,
                                     const std::vector<double>& wall_z_offset, const std::vector<bool>& body_selected,
                                     double wall_radius, double skin) {
  ++second_builds_;
  SearchWalls(p, walls, wall_z_offset, body_selected, wall_radius, skin, second_grid_, second_wall_);
}

bool NeighbourList::SortKind(const ParticleArrays& p, double skin, CellSet& set) {
  const std::size_t m = set.order.size();  // the kind's particles, in particle order
  if (m == 0) return true;
  // Positions of the kind's particles (in particle order for now), radii and
  // the uniformity test: equal radii, and grains strictly increasing in
  // particle order, i.e. at most one particle of the kind per grain.
  set.x.resize(m);
  set.z.resize(m);
  set.max_r = 0.0;
  set.uniform = true;
  for (std::size_t a = 0; a < m; ++a) {
    const std::size_t k = static_cast<std::size_t>(set.order[a]);
    set.x[a] = p.x[k];
    set.z[a] = p.z[k];
    set.max_r = std::max(set.max_r, p.radius[k]);
    set.uniform &= p.radius[k] == p.radius[static_cast<std::size_t>(set.order[0])];
    if (a > 0) set.uniform &= p.grain[k] > p.grain[static_cast<std::size_t>(set.order[a - 1])];
  }
  double x0, x1, z0, z1;
  Bounds(m, set.x.data(), x0, x1);
  Bounds(m, set.z.data(), z0, z1);
  if (!std::isfinite(x0) || !std::isfinite(x1) || !std::isfinite(z0) || !std::isfinite(z1)) return false;
  double cell = (2.0 * set.max_r + skin) * kCellMargin;
  if (!(cell > 0.0)) cell = 1.0;
  // A far-flung particle must not make the grid huge: bound the cell count first.
  cell = std::max(cell, std::max(x1 - x0, z1 - z0) / (std::sqrt(double(kMaxCellsPerItem * m)) + 1.0));
  auto grid_dims = [&](double h, long& nx, long& nz) {
    nx = static_cast<long>((x1 - x0) / h) + 1;
    nz = static_cast<long>((z1 - z0) / h) + 1;
  };
  long nx, nz;
  grid_dims(cell, nx, nz);
  while (static_cast<std::size_t>(nx * nz) > kMaxCellsPerItem * m + 64) {
    cell *= 2.0;
    grid_dims(cell, nx, nz);
  }
  set.x0 = x0;
  set.z0 = z0;
  set.inv_cell = 1.0 / cell;
  // Cells are numbered line by line along the grid's long axis ("major"), so
  // a line across the short axis is contiguous and the three cells of the
  // next line form one run of the sorted order.
  set.x_major = nx >= nz;
  set.n_major = set.x_major ? nx : nz;
  set.n_minor = set.x_major ? nz : nx;
  const std::size_t cells = static_cast<std::size_t>(nx * nz);

  // Counting sort into cells (stable: particle order within a cell).
  set.cell_start.assign(cells + 1, 0);
  set.item_cell.resize(m);
  for (std::size_t a = 0; a < m; ++a) {
    const long cx = std::min(nx - 1, static_cast<long>((set.x[a] - x0) * set.inv_cell));
    const long cz = std::min(nz - 1, static_cast<long>((set.z[a] - z0) * set.inv_cell));
    const long id = set.x_major ? cx * nz + cz : cz * nx + cx;
    set.item_cell[a] = static_cast<std::int32_t>(id);
    ++set.cell_start[id + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) set.cell_start[c + 1] += set.cell_start[c];
  set.fill.assign(set.cell_start.begin(), set.cell_start.end() - 1);
  // item_cell now maps the unsorted position to its slot; then permute.
  for (std::size_t a = 0; a < m; ++a) set.item_cell[a] = set.fill[set.item_cell[a]]++;
  std::vector<std::int32_t>& sorted = set.fill;  // reused as scratch
  sorted.resize(m);
  for (std::size_t a = 0; a < m; ++a) sorted[set.item_cell[a]] = set.order[a];
  set.order.swap(sorted);
  for (std::size_t a = 0; a < m; ++a) {
    const std::size_t k = static_cast<std::size_t>(set.order[a]);
    set.x[a] = p.x[k];
    set.z[a] = p.z[k];
  }
  // Grains and radii per slot (a uniform set keeps only its one radius, max_r).
  set.grain.resize(m);
  for (std::size_t a = 0; a < m; ++a) set.grain[a] = p.grain[static_cast<std::size_t>(set.order[a])];
  set.r.resize(m);
  if (!set.uniform) {
    for (std::size_t a = 0; a < m; ++a) set.r[a] = p.radius[static_cast<std::size_t>(set.order[a])];
  }
  return true;
}

void NeighbourList::Reserve(std::size_t need) {
  if (need > cand_i_.size()) {
    const std::size_t grow = std::max(need, 2 * cand_i_.size());
    cand_i_.resize(grow);
    cand_j_.resize(grow);
  }
}

// Half-stencil search inside one set, appending every candidate and advancing
// the count only for a kept pair (no unpredictable branch).
std::size_t NeighbourList::PairsWithin(const CellSet& set, double skin, std::size_t count) {
  if (set.size() < 2) return count;
  const double* __restrict sx = set.x.data();
  const double* __restrict sz = set.z.data();
  const double* __restrict sr = set.r.data();
  const std::int32_t* __restrict sg = set.grain.data();
  const std::int32_t* __restrict order = set.order.data();
  const std::int32_t* __restrict start = set.cell_start.data();
  const long n_major = set.n_major, n_minor = set.n_minor;
  const double uniform_cut = set.max_r + set.max_r + skin, uniform_cut2 = uniform_cut * uniform_cut;
  for (long major = 0; major < n_major; ++major) {
    for (long minor = 0; minor < n_minor; ++minor) {
      const long id = major * n_minor + minor;
      const std::int32_t own_begin = start[id], own_end = start[id + 1];
      if (own_begin == own_end) continue;
      // Run 1: the rest of the own cell and the next cell of the line.
      const std::int32_t end1 = minor + 1 < n_minor ? start[id + 2] : own_end;
      // Run 2: the three cells (minor - 1 .. minor + 1) of the next line.
      std::int32_t begin2 = 0, end2 = 0;
      if (major + 1 < n_major) {
        const long next = id + n_minor;
        begin2 = start[minor > 0 ? next - 1 : next];
        end2 = start[minor + 1 < n_minor ? next + 2 : next + 1];
      }
      // Room for every candidate of the cell's particles.
      Reserve(count + static_cast<std::size_t>(own_end - own_begin) *
                          (static_cast<std::size_t>(end1 - own_begin) + static_cast<std::size_t>(end2 - begin2)));
      std::int32_t* __restrict ci = cand_i_.data();
      std::int32_t* __restrict cj = cand_j_.data();
      for (std::int32_t a = own_begin; a < own_end; ++a) {
        const double xa = sx[a], za = sz[a];
        const std::int32_t ia = order[a];
        if (set.uniform) {
          auto scan = [&](std::int32_t lo, std::int32_t hi) {
            for (std::int32_t b = lo; b < hi; ++b) {
              const double dx = sx[b] - xa, dz = sz[b] - za;
              ci[count] = ia;
              cj[count] = order[b];
              count += dx * dx + dz * dz < uniform_cut2;
            }
          };
          scan(a + 1, end1);
          scan(begin2, end2);
        } else {
          const double ra = sr[a];
          const std::int32_t ga = sg[a];
          auto scan = [&](std::int32_t lo, std::int32_t hi) {
            for (std::int32_t b = lo; b < hi; ++b) {
              const double dx = sx[b] - xa, dz = sz[b] - za;
              const double cut = ra + sr[b] + skin;
              ci[count] = ia;
              cj[count] = order[b];
              count += (dx * dx + dz * dz < cut * cut) & (sg[b] != ga);
            }
          };
          scan(a + 1, end1);
          scan(begin2, end2);
        }
      }
    }
  }
  return count;
}

// Every particle of a against the cells of b's grid within its reach.
std::size_t NeighbourList::PairsAcross(const CellSet& a, const CellSet& b, double skin, std::size_t count) {
  if (a.size() == 0 || b.size() == 0) return count;
  const double reach = (a.max_r + b.max_r + skin) * kCellMargin;
  const double* __restrict bx = b.x.data();
  const double* __restrict bz = b.z.data();
  const double* __restrict br = b.r.data();
  const std::int32_t* __restrict bg = b.grain.data();
  const std::int32_t* __restrict border = b.order.data();
  const std::int32_t* __restrict start = b.cell_start.data();
  // Cell range [lo, hi] of b's grid covering [c - reach, c + reach] on one axis.
  auto range = [&](double c, double origin, long cells, long& lo, long& hi) {
    const double f0 = std::floor((c - reach - origin) * b.inv_cell), f1 = std::floor((c + reach - origin) * b.inv_cell);
    if (!(f1 >= 0.0) || !(f0 < static_cast<double>(cells))) return false;  // out of the grid (or not finite)
    lo = static_cast<long>(std::max(f0, 0.0));
    hi = static_cast<long>(std::min(f1, static_cast<double>(cells - 1)));
    return true;
  };
  for (std::size_t s = 0; s < a.size(); ++s) {
    const double xa = a.x[s], za = a.z[s], ra = a.uniform ? a.max_r : a.r[s];
    const std::int32_t ga = a.grain[s], ia = a.order[s];
    long maj_lo, maj_hi, min_lo, min_hi;
    if (b.x_major) {
      if (!range(xa, b.x0, b.n_major, maj_lo, maj_hi) || !range(za, b.z0, b.n_minor, min_lo, min_hi)) continue;
    } else {
      if (!range(za, b.z0, b.n_major, maj_lo, maj_hi) || !range(xa, b.x0, b.n_minor, min_lo, min_hi)) continue;
    }
    for (long major = maj_lo; major <= maj_hi; ++major) {
      const std::int32_t lo = start[major * b.n_minor + min_lo], hi = start[major * b.n_minor + min_hi + 1];
      Reserve(count + static_cast<std::size_t>(hi - lo));
      std::int32_t* __restrict ci = cand_i_.data();
      std::int32_t* __restrict cj = cand_j_.data();
      for (std::int32_t t = lo; t < hi; ++t) {
        const double dx = bx[t] - xa, dz = bz[t] - za;
        const double cut = ra + (b.uniform ? b.max_r : br[t]) + skin;
        ci[count] = ia;
        cj[count] = border[t];
        count += (dx * dx + dz * dz < cut * cut) & (bg[t] != ga);
      }
    }
  }
  return count;
}

void NeighbourList::BuildMobile(const ParticleArrays& p, double skin) {
  ++builds_;
  mobile_.Clear();
  if (p.size() == 0) return;
  // Centres (and the discs of disc scenes) and rings, each in its own grid.
  centres_.order.clear();
  rings_.order.clear();
  for (std::size_t k = 0; k < p.size(); ++k) {
    (p.kind[k] == 0 ? centres_ : rings_).order.push_back(static_cast<std::int32_t>(k));
  }
  if (!SortKind(p, skin, centres_) || !SortKind(p, skin, rings_)) {
    return;  // a blown-up state: the health check reports it, the list stays empty
  }
  Reserve(4 * p.size() + 64);
  // Class by class: centre-centre, centre-ring, ring-ring.
  std::size_t count = PairsWithin(centres_, skin, 0);
  mobile_.class_begin[1] = count;
  count = PairsAcross(centres_, rings_, skin, count);
  mobile_.class_begin[2] = count;
  count = PairsWithin(rings_, skin, count);
  mobile_.class_begin[3] = count;
  mobile_.i.assign(cand_i_.begin(), cand_i_.begin() + static_cast<std::ptrdiff_t>(count));
  mobile_.j.assign(cand_j_.begin(), cand_j_.begin() + static_cast<std::ptrdiff_t>(count));
}

void NeighbourList::PrepareWallGrid(WallGrid& grid, const WallDiscs& walls, const std::vector<double>& wall_z_offset,
                                    const std::vector<bool>& body_selected, double reach) {
  // The grid frame is that of the first selected body with a disc.
  int ref_body = -1;
  for (std::size_t w = 0; w < walls.size() && ref_body < 0; ++w) {
    if (body_selected[walls.body[w]]) ref_body = walls.body[w];
  }
  grid.frame_offset = ref_body >= 0 ? wall_z_offset[ref_body] : 0.0;
  Hasher key;
  key.Mix(reach);
  key.Mix(static_cast<std::uint64_t>(walls.size()));
  for (std::size_t b = 0; b < body_selected.size(); ++b) {
    key.Mix(static_cast<std::uint64_t>(body_selected[b]));
    if (body_selected[b]) key.Mix(wall_z_offset[b] - grid.frame_offset);
  }
  for (std::size_t w = 0; w < walls.size(); ++w) {
    key.Mix(walls.x[w]);
    key.Mix(walls.z[w]);
    key.Mix(static_cast<std::uint64_t>(walls.body[w]));
  }
  if (grid.valid && grid.key == key.h) return;
  grid.valid = true;
  grid.key = key.h;
  grid.empty = ref_body < 0;
  grid.cell_start.clear();
  grid.wall.clear();
  grid.wx.clear();
  grid.wz.clear();
  if (grid.empty) return;

  double x0 = std::numeric_limits<double>::infinity(), z0 = x0, x1 = -x0, z1 = -x0;
  std::size_t count = 0;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const int b = walls.body[w];
    if (!body_selected[b]) continue;
    const double gz = walls.z[w] + (wall_z_offset[b] - grid.frame_offset);
    x0 = std::min(x0, walls.x[w]);
    x1 = std::max(x1, walls.x[w]);
    z0 = std::min(z0, gz);
    z1 = std::max(z1, gz);
    ++count;
  }
  double h = reach * kCellMargin + 1e-12;
  // One empty cell of margin on each side: a particle outside the grid is out of reach.
  auto dims = [&](double cell, long& nx, long& nz) {
    nx = static_cast<long>((x1 - x0) / cell) + 3;
    nz = static_cast<long>((z1 - z0) / cell) + 3;
  };
  long nx, nz;
  dims(h, nx, nz);
  while (static_cast<std::size_t>(nx * nz) > 16 * count + 1024) {
    h *= 2.0;
    dims(h, nx, nz);
  }
  grid.x0 = x0 - h;
  grid.z0 = z0 - h;
  grid.inv_cell = 1.0 / h;
  grid.nx = nx;
  grid.nz = nz;
  const std::size_t cells = static_cast<std::size_t>(nx * nz);
  grid.cell_start.assign(cells + 1, 0);
  auto each_cell = [&](auto&& visit) {
    for (std::size_t w = 0; w < walls.size(); ++w) {
      const int b = walls.body[w];
      if (!body_selected[b]) continue;
      const double gz = walls.z[w] + (wall_z_offset[b] - grid.frame_offset);
      const long cx = static_cast<long>((walls.x[w] - grid.x0) * grid.inv_cell);
      const long cz = static_cast<long>((gz - grid.z0) * grid.inv_cell);
      for (long dz = -1; dz <= 1; ++dz) {
        for (long dx = -1; dx <= 1; ++dx) {
          const long xx = cx + dx, zz = cz + dz;
          if (xx < 0 || xx >= nx || zz < 0 || zz >= nz) continue;
          visit(static_cast<std::size_t>(zz * nx + xx), w);
        }
      }
    }
  };
  each_cell([&](std::size_t c, std::size_t) { ++grid.cell_start[c + 1]; });
  for (std::size_t c = 0; c < cells; ++c) grid.cell_start[c + 1] += grid.cell_start[c];
  const std::size_t entries = static_cast<std::size_t>(grid.cell_start[cells]);
  grid.wall.resize(entries);
  grid.wx.resize(entries);
  grid.wz.resize(entries);
  std::vector<std::int32_t> fill(grid.cell_start.begin(), grid.cell_start.end() - 1);
  each_cell([&](std::size_t c, std::size_t w) {
    const std::size_t at = static_cast<std::size_t>(fill[c]++);
    grid.wall[at] = static_cast<std::int32_t>(w);
    grid.wx[at] = walls.x[w];
    grid.wz[at] = walls.z[w];  // body frame; the body's offset is added at the query
  });
}

void NeighbourList::SearchWalls(const ParticleArrays& p, const WallDiscs& walls,
                                const std::vector<double>& wall_z_offset, const std::vector<bool>& body_selected,
                                double wall_radius, double skin, WallGrid& grid, PairList& out) {
  out.Clear();
  const std::size_t n = p.size();
  if (n == 0 || walls.size() == 0) return;
  double max_r = 0.0;
  for (std::size_t k = 0; k < n; ++k) max_r = std::max(max_r, p.radius[k]);
  PrepareWallGrid(grid, walls, wall_z_offset, body_selected, max_r + wall_radius + skin);
  if (grid.empty) return;
  std::array<double, kMaxBodies> offset{};
  for (std::size_t b = 0; b < wall_z_offset.size() && b < kMaxBodies; ++b) offset[b] = wall_z_offset[b];

  // Centres first, then rings: two classes by the mobile sub-particle's kind.
  wall_i_.clear();
  wall_j_.clear();
  wall_class_.clear();
  const double nxd = static_cast<double>(grid.nx), nzd = static_cast<double>(grid.nz);
  for (std::size_t i = 0; i < n; ++i) {
    const double fx = (p.x[i] - grid.x0) * grid.inv_cell;
    const double fz = (p.z[i] - grid.frame_offset - grid.z0) * grid.inv_cell;
    if (!(fx >= 0.0 && fx < nxd && fz >= 0.0 && fz < nzd)) continue;  // out of reach (or not finite)
    const std::size_t c = static_cast<std::size_t>(static_cast<long>(fz) * grid.nx + static_cast<long>(fx));
    const std::int32_t lo = grid.cell_start[c], hi = grid.cell_start[c + 1];
    if (lo == hi) continue;
    const double cut = p.radius[i] + wall_radius + skin;
    for (std::int32_t e = lo; e < hi; ++e) {
      const std::int32_t w = grid.wall[e];
      const double dx = grid.wx[e] - p.x[i], dz = grid.wz[e] + offset[walls.body[w]] - p.z[i];
      if (dx * dx + dz * dz < cut * cut) {
        wall_i_.push_back(static_cast<std::int32_t>(i));
        wall_j_.push_back(w);
        wall_class_.push_back(p.kind[i]);
      }
    }
  }
  GroupByClass(wall_i_.data(), wall_j_.data(), wall_class_.data(), wall_i_.size(), 2, out);
}

void NeighbourList::BuildBruteForce(const ParticleArrays& p, const WallDiscs& walls,
                                    const std::vector<double>& wall_z_offset, const std::vector<bool>& body_active,
                                    double wall_radius, double skin) {
  ++builds_;
  mobile_.Clear();
  wall_.Clear();
  second_wall_.Clear();
  const std::size_t n = p.size();
  std::vector<std::int32_t> mi, mj, wi, wj;
  std::vector<std::uint8_t> mc, wc;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (p.grain[i] == p.grain[j]) continue;
      const double dx = p.x[j] - p.x[i], dz = p.z[j] - p.z[i];
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (dx * dx + dz * dz < cut * cut) {
        mi.push_back(static_cast<std::int32_t>(i));
        mj.push_back(static_cast<std::int32_t>(j));
        mc.push_back(static_cast<std::uint8_t>(p.kind[i] + p.kind[j]));
      }
    }
    for (std::size_t w = 0; w < walls.size(); ++w) {
      if (!body_active[walls.body[w]]) continue;
      const double dx = walls.x[w] - p.x[i], dz = walls.z[w] + wall_z_offset[walls.body[w]] - p.z[i];
      const double cut = p.radius[i] + wall_radius + skin;
      if (dx * dx + dz * dz < cut * cut) {
        wi.push_back(static_cast<std::int32_t>(i));
        wj.push_back(static_cast<std::int32_t>(w));
        wc.push_back(p.kind[i]);
      }
    }
  }
  GroupByClass(mi.data(), mj.data(), mc.data(), mi.size(), 3, mobile_);
  GroupByClass(wi.data(), wj.data(), wc.data(), wi.size(), 2, wall_);
}

}  // namespace vibrobed
