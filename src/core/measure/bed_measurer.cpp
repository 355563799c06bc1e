#include "vibrobed/core/measure/bed_measurer.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "../forces/forces.hpp"
#include "vibrobed/core/contact_law.hpp"
#include "vibrobed/core/measure/stationarity.hpp"
#include "vibrobed/core/world.hpp"

namespace vibrobed {
namespace {

std::atomic<std::int64_t> g_instances{0};
std::atomic<std::int64_t> g_evaluations{0};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Mean of the finite entries, NaN if none.
double FiniteMean(const double* v, int n) {
  double sum = 0.0;
  int count = 0;
  for (int k = 0; k < n; ++k) {
    if (std::isfinite(v[k])) {
      sum += v[k];
      ++count;
    }
  }
  return count > 0 ? sum / count : kNaN;
}

// Per-phase series [k] (over periods) to a PhaseSeries.
PhaseSeries Summarise(const std::vector<std::vector<double>>& series, std::size_t first, int phases) {
  PhaseSeries out;
  if (series.size() < first + static_cast<std::size_t>(phases)) return out;
  const std::size_t periods = series[first].size();
  std::vector<double> averaged(periods, kNaN);
  std::vector<double> row(static_cast<std::size_t>(phases));
  for (std::size_t p = 0; p < periods; ++p) {
    for (int k = 0; k < phases; ++k) row[static_cast<std::size_t>(k)] = series[first + k][p];
    averaged[p] = FiniteMean(row.data(), phases);
  }
  for (int k = 0; k < phases; ++k) {
    const SeriesStats s = CorrelatedStats(series[first + k]);
    out.phase_mean.push_back(s.mean);
    out.phase_sem.push_back(s.sem);
  }
  const SeriesStats all = CorrelatedStats(averaged);
  out.mean = all.mean;
  out.sem = all.sem;
  out.inefficiency = all.inefficiency;
  return out;
}

}  // namespace

std::int64_t BedMeasurer::instances() { return g_instances.load(); }
std::int64_t BedMeasurer::evaluations() { return g_evaluations.load(); }

BedMeasurer::BedMeasurer(const SceneDef& scene, long steps_per_period)
    : scene_(scene),
      spp_(steps_per_period),
      phases_(std::clamp(scene.measure.phases, 1, kMaxMeasurePhases)),
      fields_(scene.measure.fields),
      tube_force_(scene.measure.tube_force),
      mouth_flux_(scene.measure.mouth_flux) {
  if (!scene.tube.enabled) throw std::invalid_argument("the bed measurements need a tube");
  ++g_instances;
  const std::size_t n_phases = static_cast<std::size_t>(phases_);
  x_left_ = scene.vessel.width / 2 - scene.tube.dc / 2;
  x_right_ = scene.vessel.width / 2 + scene.tube.dc / 2;
  mouth_z_ = scene.tube.hs;
  if (fields_) {
    const std::size_t region_values = static_cast<std::size_t>(kRegionCount) * kQuantityCount * n_phases;
    region_now_.assign(region_values, kNaN);
    region_series_.resize(region_values);
    cell_ = scene.measure.field_cell;
    nx_ = static_cast<int>(std::ceil(scene.vessel.width / cell_));
    nz_ = static_cast<int>(std::ceil((scene.tube.hs + scene.tube.hc) / cell_));
    const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(nz_);
    cell_now_.assign(kQuantityCount * n_phases * cells, kNaN);
    cell_series_.resize(kQuantityCount * cells);
  }
  if (tube_force_) {
    force_now_.assign(kTubeForceCount * n_phases, 0.0);
    bin_steps_.assign(n_phases, 0);
    force_series_.resize(kTubeForceCount * n_phases);
  }
  if (mouth_flux_) {
    flux_now_.assign(n_phases, 0.0);
    flux_series_.resize(n_phases);
  }
}

int BedMeasurer::PhaseOfStep(long s) const {
  const long done = s + 1;
  if (done == spp_) return 0;
  for (int k = 1; k < phases_; ++k) {
    if (done == std::lround(static_cast<double>(k) * static_cast<double>(spp_) / phases_)) return k;
  }
  return -1;
}

int BedMeasurer::BinOfStep(long s) const {
  return static_cast<int>(std::min<long>(phases_ - 1, s * phases_ / spp_));
}

void BedMeasurer::Begin(const World& world) {
  if (!mouth_flux_) return;
  const ParticleArrays& p = world.particles();
  const int per = world.per_grain();
  prev_z_.resize(static_cast<std::size_t>(world.grain_count()));
  for (int g = 0; g < world.grain_count(); ++g) prev_z_[static_cast<std::size_t>(g)] = p.z[static_cast<std::size_t>(g) * static_cast<std::size_t>(per)];
}

void BedMeasurer::AfterStep(const World& world, long step_in_period) {
  const int bin = BinOfStep(step_in_period);
  if (tube_force_) AddTubeForce(world, bin);
  if (mouth_flux_) {
    const ParticleArrays& p = world.particles();
    const int per = world.per_grain(), n = world.grain_count();
    scratch_x_.resize(static_cast<std::size_t>(n));
    scratch_z_.resize(static_cast<std::size_t>(n));
    for (int g = 0; g < n; ++g) {
      scratch_x_[static_cast<std::size_t>(g)] = p.x[static_cast<std::size_t>(g) * static_cast<std::size_t>(per)];
      scratch_z_[static_cast<std::size_t>(g)] = p.z[static_cast<std::size_t>(g) * static_cast<std::size_t>(per)];
    }
    TrackFlux(scratch_x_, scratch_z_, bin);
  }
  if (fields_) {
    const int phase = PhaseOfStep(step_in_period);
    if (phase >= 0) SampleFields(world, phase);
  }
}

void BedMeasurer::AddTubeForce(const World& world, int bin) {
  ++g_evaluations;
  const ParticleArrays& p = world.particles();
  const WallDiscs& walls = world.walls();
  const SceneDef& scene = world.scene();
  // The World's own law: contact.stiffness_scale resolved in the StepPlan.
  const SpringDashpot law{world.plan().contact_k, world.plan().contact_gamma, scene.contact.clip_tensile};
  const double rt = TubeDiscRadius(scene);
  // Below the lowest disc centre of the columns a contact loads the column's end (bed_measures.hpp).
  const double lowest = scene.tube.hs + world.BodyOffset(kTubeBody);
  const double centre = scene.vessel.width / 2;
  const std::size_t n_phases = static_cast<std::size_t>(phases_), k = static_cast<std::size_t>(bin);
  for (const PairList* list : {&world.neighbours().wall(), &world.neighbours().second_wall()}) {
    for (std::size_t q = 0; q < list->size(); ++q) {
      const std::size_t w = static_cast<std::size_t>(list->j[q]);
      if (walls.body[w] != kTubeBody) continue;
      const std::size_t i = static_cast<std::size_t>(list->i[q]);
      const double dx = walls.x[w] - p.x[i], dz = walls.z[w] + world.BodyOffset(kTubeBody) - p.z[i];
      const double rest = p.radius[i] + rt, d2 = dx * dx + dz * dz;
      if (d2 >= rest * rest || d2 < kMinDistance2) continue;
      const double d = std::sqrt(d2), nx = dx / d, nz = dz / d;
      const double vn = -p.vsx[i] * nx - p.vsz[i] * nz;
      const double f = law.Evaluate(d - rest, vn);  // on the sub-particle, along n (towards the disc)
      // The face: the side of the column the sub-particle is on; inner faces look at the tube's axis.
      if (p.z[i] < lowest) {
        force_now_[kForceZEnd * n_phases + k] += -f * nz;
        continue;
      }
      const double side = p.x[i] >= walls.x[w] ? 1.0 : -1.0;
      const bool inner = (walls.x[w] < centre) == (side > 0.0);
      force_now_[(inner ? kForceZInner : kForceZOuter) * n_phases + k] += -f * nz;
      force_now_[(inner ? kForceNInner : kForceNOuter) * n_phases + k] += f * nx * side;
    }
  }
  if (HasFlatTube(scene)) {
    const FlatColumns columns = FlatColumnsOf(scene);
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (int c = 0; c < 2; ++c) {
        ColumnContactPoint contact;
        if (!FlatColumnContact(columns, c, p.x[i], p.z[i], p.radius[i], contact)) continue;
        const double vn = -p.vsx[i] * contact.nx - p.vsz[i] * contact.nz;
        const double f = law.Evaluate(contact.stretch, vn);
        if (p.z[i] < columns.z0) {
          force_now_[kForceZEnd * n_phases + k] += -f * contact.nz;
          continue;
        }
        const double side = p.x[i] >= columns.x[c] ? 1.0 : -1.0;
        const bool inner = (columns.x[c] < centre) == (side > 0.0);
        force_now_[(inner ? kForceZInner : kForceZOuter) * n_phases + k] += -f * contact.nz;
        force_now_[(inner ? kForceNInner : kForceNOuter) * n_phases + k] += f * contact.nx * side;
      }
    }
  }
  ++bin_steps_[k];
}

void BedMeasurer::TrackFlux(const std::vector<double>& x, const std::vector<double>& z, int bin) {
  ++g_evaluations;
  if (prev_z_.size() != z.size()) prev_z_ = z;
  for (std::size_t g = 0; g < z.size(); ++g) {
    const double before = prev_z_[g], now = z[g];
    prev_z_[g] = now;
    if (!(x[g] > x_left_ && x[g] < x_right_)) continue;
    if (before < mouth_z_ && now >= mouth_z_) flux_now_[static_cast<std::size_t>(bin)] += 1.0;
    if (before >= mouth_z_ && now < mouth_z_) flux_now_[static_cast<std::size_t>(bin)] -= 1.0;
  }
}

void BedMeasurer::SampleFields(const World& world, int phase) {
  ++g_evaluations;
  const std::size_t n_phases = static_cast<std::size_t>(phases_), k = static_cast<std::size_t>(phase);
  GatherGrains(world, grains_);
  GatherContacts(world, grains_, contacts_);
  const ParticleArrays& p = world.particles();
  const std::array<Region, kRegionCount> regions = RegionBoxes(scene_, world.vessel_z());
  for (int r = 0; r < kRegionCount; ++r) {
    const std::array<double, kQuantityCount> v = MeasureRegion(regions[r], p, grains_, contacts_);
    for (int q = 0; q < kQuantityCount; ++q) region_now_[(static_cast<std::size_t>(r) * static_cast<std::size_t>(kQuantityCount) + static_cast<std::size_t>(q)) * n_phases + k] = v[q];
  }
  // Cells: each a one-box region; the grains and contacts are binned first so
  // that a cell sees only its own grains and the contacts whose branch can reach it.
  const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(nz_);
  std::vector<std::vector<std::size_t>> cell_contacts(cells);
  for (std::size_t c = 0; c < contacts_.ax.size(); ++c) {
    const double x0 = std::min(contacts_.ax[c], contacts_.bx[c]), x1 = std::max(contacts_.ax[c], contacts_.bx[c]);
    const double z0 = std::min(contacts_.az[c], contacts_.bz[c]), z1 = std::max(contacts_.az[c], contacts_.bz[c]);
    const int i0 = std::max(0, static_cast<int>(std::floor(x0 / cell_)));
    const int i1 = std::min(nx_ - 1, static_cast<int>(std::floor(x1 / cell_)));
    const int j0 = std::max(0, static_cast<int>(std::floor(z0 / cell_)));
    const int j1 = std::min(nz_ - 1, static_cast<int>(std::floor(z1 / cell_)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) cell_contacts[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i)].push_back(c);
    }
  }
  auto cell_of = [&](double x, double z) -> long {
    const long i = static_cast<long>(std::floor(x / cell_)), j = static_cast<long>(std::floor(z / cell_));
    if (i < 0 || j < 0 || i >= nx_ || j >= nz_) return -1;
    return j * nx_ + i;
  };
  std::vector<std::vector<std::size_t>> cell_subs(cells), cell_grains(cells);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (const long c = cell_of(p.x[i], p.z[i]); c >= 0) cell_subs[static_cast<std::size_t>(c)].push_back(i);
  }
  for (std::size_t g = 0; g < grains_.x.size(); ++g) {
    if (const long c = cell_of(grains_.x[g], grains_.z[g]); c >= 0) cell_grains[static_cast<std::size_t>(c)].push_back(g);
  }
  ParticleArrays subs;
  GrainState grains;
  ContactSet contacts;
  for (std::size_t c = 0; c < cells; ++c) {
    const int i = static_cast<int>(c % static_cast<std::size_t>(nx_)), j = static_cast<int>(c / static_cast<std::size_t>(nx_));
    const Region box = {Box{i * cell_, (i + 1) * cell_, j * cell_, (j + 1) * cell_}};
    subs.x.clear(), subs.z.clear(), subs.radius.clear();
    for (std::size_t s : cell_subs[c]) {
      subs.x.push_back(p.x[s]);
      subs.z.push_back(p.z[s]);
      subs.radius.push_back(p.radius[s]);
    }
    for (auto* v : {&grains.x, &grains.z, &grains.vx, &grains.vz, &grains.mass}) v->clear();
    for (std::size_t g : cell_grains[c]) {
      grains.x.push_back(grains_.x[g]);
      grains.z.push_back(grains_.z[g]);
      grains.vx.push_back(grains_.vx[g]);
      grains.vz.push_back(grains_.vz[g]);
      grains.mass.push_back(grains_.mass[g]);
    }
    contacts.Clear();
    for (std::size_t q : cell_contacts[c]) {
      contacts.ax.push_back(contacts_.ax[q]);
      contacts.az.push_back(contacts_.az[q]);
      contacts.bx.push_back(contacts_.bx[q]);
      contacts.bz.push_back(contacts_.bz[q]);
      contacts.fx.push_back(contacts_.fx[q]);
      contacts.fz.push_back(contacts_.fz[q]);
    }
    const std::array<double, kQuantityCount> v = MeasureRegion(box, subs, grains, contacts);
    for (int q = 0; q < kQuantityCount; ++q) cell_now_[(q * n_phases + k) * cells + c] = v[q];
  }
}

void BedMeasurer::EndPeriod() {
  const std::size_t n_phases = static_cast<std::size_t>(phases_);
  if (fields_) {
    for (std::size_t s = 0; s < region_now_.size(); ++s) region_series_[s].push_back(region_now_[s]);
    std::fill(region_now_.begin(), region_now_.end(), kNaN);
    const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(nz_);
    for (std::size_t q = 0; q < kQuantityCount; ++q) {
      for (std::size_t c = 0; c < cells; ++c) {
        double sum = 0.0;
        int n = 0;
        for (std::size_t k = 0; k < n_phases; ++k) {
          const double v = cell_now_[(q * n_phases + k) * cells + c];
          if (std::isfinite(v)) sum += v, ++n;
        }
        cell_series_[q * cells + c].push_back(n > 0 ? sum / n : kNaN);
      }
    }
    std::fill(cell_now_.begin(), cell_now_.end(), kNaN);
  }
  if (tube_force_) {
    for (std::size_t f = 0; f < kTubeForceCount; ++f) {
      for (std::size_t k = 0; k < n_phases; ++k) {
        const long n = bin_steps_[k];
        force_series_[f * n_phases + k].push_back(n > 0 ? force_now_[f * n_phases + k] / static_cast<double>(n) : kNaN);
      }
    }
    std::fill(force_now_.begin(), force_now_.end(), 0.0);
    std::fill(bin_steps_.begin(), bin_steps_.end(), 0);
  }
  if (mouth_flux_) {
    for (std::size_t k = 0; k < n_phases; ++k) flux_series_[k].push_back(flux_now_[k]);
    std::fill(flux_now_.begin(), flux_now_.end(), 0.0);
  }
}

BedMeasures BedMeasurer::Finish() const {
  BedMeasures out;
  out.phases = phases_;
  out.fields = fields_;
  out.tube_force = tube_force_;
  out.mouth_flux = mouth_flux_;
  const std::size_t n_phases = static_cast<std::size_t>(phases_);
  if (fields_) {
    for (int r = 0; r < kRegionCount; ++r) {
      for (int q = 0; q < kQuantityCount; ++q) {
        out.region[r][q] = Summarise(region_series_, (static_cast<std::size_t>(r) * static_cast<std::size_t>(kQuantityCount) + static_cast<std::size_t>(q)) * n_phases, phases_);
      }
    }
    out.nx = nx_;
    out.nz = nz_;
    out.cell = cell_;
    const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(nz_);
    for (std::size_t q = 0; q < kQuantityCount; ++q) {
      for (std::size_t c = 0; c < cells; ++c) {
        const SeriesStats s = CorrelatedStats(cell_series_[q * cells + c]);
        out.cell_mean[q].push_back(s.mean);
        out.cell_sem[q].push_back(s.sem);
      }
    }
  }
  if (tube_force_) {
    for (int f = 0; f < kTubeForceCount; ++f) out.tube[f] = Summarise(force_series_, f * n_phases, phases_);
  }
  if (mouth_flux_) {
    // Crossings per bin summed over the bins: the net flux per period (a sum, not a mean, over phases).
    out.mouth_flux_up = Summarise(flux_series_, 0, phases_);
    out.mouth_flux_up.mean *= phases_;
    out.mouth_flux_up.sem *= phases_;
  }
  return out;
}

}  // namespace vibrobed
