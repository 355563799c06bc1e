#include "vibrobed/core/measure/flow_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "cell_edges.hpp"
#include "vibrobed/core/world.hpp"

namespace vibrobed {
namespace {

// row * width + col of non-negative cell coordinates, computed in std::size_t
// (also the sizes of the count arrays: CellIndex(rows, width, 0)).
std::size_t CellIndex(int row, int width, int col) {
  return static_cast<std::size_t>(row) * static_cast<std::size_t>(width) + static_cast<std::size_t>(col);
}

}  // namespace

FlowTracker::FlowTracker(const SceneDef& scene) {
  cell_ = scene.grains.shape == GrainShape::kDisc ? 2 * scene.grains.disc_radius : 2 * scene.grains.centre_radius;
  nx_ = std::max(1, static_cast<int>(std::ceil(scene.vessel.width / cell_ - 1e-9)));
  nz_ = std::max(1, static_cast<int>(std::ceil(scene.vessel.height / cell_ - 1e-9)));
  vertical_.assign(CellIndex(nz_, nx_ - 1, 0), 0);
  horizontal_.assign(CellIndex(nz_ - 1, nx_, 0), 0);
  period_vertical_ = vertical_;
  period_horizontal_ = horizontal_;
  face_gross_.assign(vertical_.size() + horizontal_.size(), 0);
  // Groups of the noise floor: vertical and horizontal faces of kFloorGroupRows rows each.
  for (std::size_t k = 0; k < vertical_.size(); ++k) {
    face_group_.push_back(2 * static_cast<int>(k / static_cast<std::size_t>(nx_ - 1) / kFloorGroupRows));
  }
  for (std::size_t k = 0; k < horizontal_.size(); ++k) {
    face_group_.push_back(2 * static_cast<int>(k / static_cast<std::size_t>(nx_) / kFloorGroupRows) + 1);
  }
  disp_x_.assign(CellIndex(nz_, nx_, 0), 0.0);
  disp_z_ = disp_x_;
  edge_x_ = CellEdges(cell_, nx_);
  edge_z_ = CellEdges(cell_, nz_);
}

// Cells outside the grid are clamped to its edge: crossings beyond the vessel are not counted.
void FlowTracker::CellOf(double x, double z, int& i, int& j) const {
  const double fi = std::floor(x / cell_), fj = std::floor(z / cell_);
  i = static_cast<int>(std::clamp(std::isfinite(fi) ? fi : 0.0, 0.0, static_cast<double>(nx_ - 1)));
  j = static_cast<int>(std::clamp(std::isfinite(fj) ? fj : 0.0, 0.0, static_cast<double>(nz_ - 1)));
}

void FlowTracker::Begin(const std::vector<double>& x, const std::vector<double>& z) {
  cell_i_.resize(x.size());
  cell_j_.resize(x.size());
  for (std::size_t g = 0; g < x.size(); ++g) CellOf(x[g], z[g], cell_i_[g], cell_j_[g]);
  strobe_x_ = x;
  strobe_z_ = z;
}

// A jump over several cells counts every face passed: first along x in the old row, then along z.
void FlowTracker::Cross(int g, int i, int j) {
  int ci = cell_i_[g];
  const int cj = cell_j_[g];
  while (ci != i) {
    const int step = i > ci ? 1 : -1;
    const int face = step > 0 ? ci : ci - 1;
    const std::size_t k = CellIndex(cj, nx_ - 1, face);
    vertical_[k] += step;
    period_vertical_[k] += step;
    ++face_gross_[k];
    ++period_gross_count_;
    ci += step;
  }
  int cz = cj;
  while (cz != j) {
    const int step = j > cz ? 1 : -1;
    const int face = step > 0 ? cz : cz - 1;
    const std::size_t k = CellIndex(face, nx_, i);
    horizontal_[k] += step;
    period_horizontal_[k] += step;
    ++face_gross_[vertical_.size() + k];
    ++period_gross_count_;
    cz += step;
  }
  cell_i_[g] = i;
  cell_j_[g] = j;
}

// Most grains stay in their cell from one step to the next: the edges tell
// without the two divisions of CellOf, and give exactly its answer.
void FlowTracker::TrackGrain(std::size_t g, double x, double z) {
  const std::size_t ci = static_cast<std::size_t>(cell_i_[g]), cj = static_cast<std::size_t>(cell_j_[g]);
  if (!edge_x_.empty() && !edge_z_.empty() && x >= edge_x_[ci] && x < edge_x_[ci + 1] && z >= edge_z_[cj] &&
      z < edge_z_[cj + 1]) {
    return;
  }
  int i, j;
  CellOf(x, z, i, j);
  if (i != cell_i_[g] || j != cell_j_[g]) Cross(static_cast<int>(g), i, j);
}

void FlowTracker::Track(const std::vector<double>& x, const std::vector<double>& z) {
  for (std::size_t g = 0; g < x.size(); ++g) TrackGrain(g, x[g], z[g]);
}

void FlowTracker::Strobe(const std::vector<double>& x, const std::vector<double>& z) {
  long sum = 0;
  for (long f : period_vertical_) sum += std::labs(f);
  for (long f : period_horizontal_) sum += std::labs(f);
  period_I_.push_back(static_cast<double>(sum));
  period_gross_.push_back(static_cast<double>(period_gross_count_));
  for (long f : period_vertical_) period_nets_.push_back(static_cast<int>(f));
  for (long f : period_horizontal_) period_nets_.push_back(static_cast<int>(f));
  std::fill(period_vertical_.begin(), period_vertical_.end(), 0);
  std::fill(period_horizontal_.begin(), period_horizontal_.end(), 0);
  period_gross_count_ = 0;
  for (std::size_t g = 0; g < x.size(); ++g) {
    int i, j;
    CellOf(strobe_x_[g], strobe_z_[g], i, j);
    const std::size_t c = CellIndex(j, nx_, i);
    disp_x_[c] += x[g] - strobe_x_[g];
    disp_z_[c] += z[g] - strobe_z_[g];
  }
  strobe_x_ = x;
  strobe_z_ = z;
}

double FlowTracker::I() const {
  long sum = 0;
  for (long f : vertical_) sum += std::labs(f);
  for (long f : horizontal_) sum += std::labs(f);
  return static_cast<double>(sum);
}

NoiseFloor FlowTracker::EstimateFloor() const {
  return EstimateNoiseFloor(period_nets_, face_group_, face_gross_);
}

void FlowTracker::FlowField(std::vector<double>& jx, std::vector<double>& jz) const {
  jx.assign(CellIndex(nz_, nx_, 0), 0.0);
  jz = jx;
  for (int j = 0; j < nz_; ++j) {
    for (int i = 0; i < nx_; ++i) {
      const double left = i > 0 ? static_cast<double>(vertical_[j * (nx_ - 1) + i - 1]) : 0.0;
      const double right = i < nx_ - 1 ? static_cast<double>(vertical_[j * (nx_ - 1) + i]) : 0.0;
      const double bottom = j > 0 ? static_cast<double>(horizontal_[(j - 1) * nx_ + i]) : 0.0;
      const double top = j < nz_ - 1 ? static_cast<double>(horizontal_[j * nx_ + i]) : 0.0;
      jx[j * nx_ + i] = 0.5 * (left + right);
      jz[j * nx_ + i] = 0.5 * (bottom + top);
    }
  }
}

void FlowTracker::VesselFrameCentres(const World& world, std::vector<double>& x, std::vector<double>& z) {
  const ParticleArrays& p = world.particles();
  const double zv = world.vessel_z();
  x.clear();
  z.clear();
  for (std::size_t i = 0; i < p.size(); i += world.per_grain()) {
    x.push_back(p.x[i]);
    z.push_back(p.z[i] - zv);
  }
}

void FlowTracker::Begin(const World& world) {
  VesselFrameCentres(world, scratch_x_, scratch_z_);
  Begin(scratch_x_, scratch_z_);
}

// The centres read in place, with the same vessel-frame z as VesselFrameCentres.
void FlowTracker::Track(const World& world) {
  const ParticleArrays& p = world.particles();
  const double zv = world.vessel_z();
  const std::size_t stride = static_cast<std::size_t>(world.per_grain());
  for (std::size_t g = 0, i = 0; i < p.size(); ++g, i += stride) TrackGrain(g, p.x[i], p.z[i] - zv);
}

void FlowTracker::Strobe(const World& world) {
  VesselFrameCentres(world, scratch_x_, scratch_z_);
  Strobe(scratch_x_, scratch_z_);
}

}  // namespace vibrobed
