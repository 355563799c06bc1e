// Grains as rigid bodies, their contacts with the forces the integrator
// applied, the named regions and one region's packing, temperature and
// coarse-grained stress (docs/MEASUREMENTS.md §2).
#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>

#include "../forces/forces.hpp"
#include "vibrobed/core/contact_law.hpp"
#include "vibrobed/core/measure/bed_measures.hpp"
#include "vibrobed/core/world.hpp"

namespace vibrobed {

double SegmentFractionInside(const Box& box, double ax, double az, double bx, double bz) {
  double t0 = 0.0, t1 = 1.0;
  const double dx = bx - ax, dz = bz - az;
  // Liang-Barsky: p t <= q for each of the four edges.
  const double p[4] = {-dx, dx, -dz, dz};
  const double q[4] = {ax - box.x0, box.x1 - ax, az - box.z0, box.z1 - az};
  for (int e = 0; e < 4; ++e) {
    if (p[e] == 0.0) {
      if (q[e] < 0.0) return 0.0;
      continue;
    }
    const double t = q[e] / p[e];
    if (p[e] < 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 >= t1) return 0.0;
  }
  if (dx == 0.0 && dz == 0.0) return box.Contains(ax, az) ? 1.0 : 0.0;
  return t1 - t0;
}

void GatherGrains(const World& world, GrainState& out) {
  const ParticleArrays& p = world.particles();
  const int n = world.grain_count(), per = world.per_grain();
  const double m = world.scene().grains.sub_mass;
  for (auto* v : {&out.x, &out.z, &out.vx, &out.vz, &out.mass}) v->assign(static_cast<std::size_t>(n), 0.0);
  for (int g = 0; g < n; ++g) {
    double x = 0, z = 0, vx = 0, vz = 0;
    for (int s = 0; s < per; ++s) {
      const std::size_t i = static_cast<std::size_t>(g) * static_cast<std::size_t>(per) + static_cast<std::size_t>(s);
      x += p.x[i];
      z += p.z[i];
      vx += p.vx[i];
      vz += p.vz[i];
    }
    const std::size_t gi = static_cast<std::size_t>(g);
    out.x[gi] = x / per;
    out.z[gi] = z / per;
    out.vx[gi] = vx / per;
    out.vz[gi] = vz / per;
    out.mass[gi] = m * per;
  }
}

void ContactSet::Clear() {
  for (auto* v : {&ax, &az, &bx, &bz, &fx, &fz}) v->clear();
}

void GatherContacts(const World& world, const GrainState& grains, ContactSet& out) {
  out.Clear();
  const ParticleArrays& p = world.particles();
  const SceneDef& scene = world.scene();
  // The World's own law: contact.stiffness_scale resolved in the StepPlan.
  const SpringDashpot law{world.plan().contact_k, world.plan().contact_gamma, scene.contact.clip_tensile};
  auto add = [&](int i, double bx, double bz, double f, double nx, double nz) {
    const std::size_t g = static_cast<std::size_t>(p.grain[static_cast<std::size_t>(i)]);
    out.ax.push_back(grains.x[g]);
    out.az.push_back(grains.z[g]);
    out.bx.push_back(bx);
    out.bz.push_back(bz);
    out.fx.push_back(f * nx);
    out.fz.push_back(f * nz);
  };
  const PairList& pairs = world.neighbours().mobile();
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const std::size_t a = static_cast<std::size_t>(pairs.i[q]), b = static_cast<std::size_t>(pairs.j[q]);
    const double dx = p.x[b] - p.x[a], dz = p.z[b] - p.z[a];
    const double d2 = dx * dx + dz * dz, rest = p.radius[a] + p.radius[b];
    if (d2 >= rest * rest || d2 < kMinDistance2) continue;
    const double d = std::sqrt(d2), nx = dx / d, nz = dz / d;
    const double vn = (p.vsx[b] - p.vsx[a]) * nx + (p.vsz[b] - p.vsz[a]) * nz;
    const double f = law.Evaluate(d - rest, vn);  // on a along n
    const std::size_t gb = static_cast<std::size_t>(p.grain[b]);
    add(static_cast<int>(a), grains.x[gb], grains.z[gb], f, nx, nz);
  }
  const WallDiscs& walls = world.walls();
  for (const PairList* list : {&world.neighbours().wall(), &world.neighbours().second_wall()}) {
    for (std::size_t q = 0; q < list->size(); ++q) {
      const std::size_t i = static_cast<std::size_t>(list->i[q]);
      const std::size_t w = static_cast<std::size_t>(list->j[q]);
      const Body body = static_cast<Body>(walls.body[w]);
      const double wz = walls.z[w] + world.BodyOffset(body);
      const double wvz = body == kTubeBody ? 0.0 : world.vessel_vz();
      const double dx = walls.x[w] - p.x[i], dz = wz - p.z[i];
      const double rest = p.radius[i] + (body == kTubeBody ? TubeDiscRadius(scene) : scene.vessel.wall_radius);
      const double d2 = dx * dx + dz * dz;
      if (d2 >= rest * rest || d2 < kMinDistance2) continue;
      const double d = std::sqrt(d2), nx = dx / d, nz = dz / d;
      const double vn = (0.0 - p.vsx[i]) * nx + (wvz - p.vsz[i]) * nz;
      add(static_cast<int>(i), walls.x[w], wz, law.Evaluate(d - rest, vn), nx, nz);
    }
  }
  if (HasFlatTube(scene)) {  // the smooth tube: branch to the closest point of the column's centre line
    const FlatColumns columns = FlatColumnsOf(scene);
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (int c = 0; c < 2; ++c) {
        ColumnContactPoint k;
        if (!FlatColumnContact(columns, c, p.x[i], p.z[i], p.radius[i], k)) continue;
        const double vn = -p.vsx[i] * k.nx - p.vsz[i] * k.nz;
        add(static_cast<int>(i), k.px, k.pz, law.Evaluate(k.stretch, vn), k.nx, k.nz);
      }
    }
  }
}

std::array<double, kQuantityCount> MeasureRegion(const Region& region, const ParticleArrays& p,
                                                 const GrainState& grains, const ContactSet& contacts) {
  std::array<double, kQuantityCount> out{};
  double area = 0.0;
  for (const Box& b : region) area += b.Area();
  auto inside = [&](double x, double z) {
    return std::any_of(region.begin(), region.end(), [&](const Box& b) { return b.Contains(x, z); });
  };
  if (!(area > 0.0)) {
    out.fill(std::numeric_limits<double>::quiet_NaN());
    return out;
  }
  double disc_area = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (inside(p.x[i], p.z[i])) disc_area += std::numbers::pi * p.radius[i] * p.radius[i];
  }
  // Mean velocity of the grains in the region, then the fluctuations about it.
  double mass = 0.0, ux = 0.0, uz = 0.0;
  int n = 0;
  for (std::size_t g = 0; g < grains.x.size(); ++g) {
    if (!inside(grains.x[g], grains.z[g])) continue;
    mass += grains.mass[g];
    ux += grains.mass[g] * grains.vx[g];
    uz += grains.mass[g] * grains.vz[g];
    ++n;
  }
  Eigen::Matrix2d kinetic = Eigen::Matrix2d::Zero();
  double fluct2 = 0.0;
  if (n > 0) {
    ux /= mass;
    uz /= mass;
    for (std::size_t g = 0; g < grains.x.size(); ++g) {
      if (!inside(grains.x[g], grains.z[g])) continue;
      const Eigen::Vector2d dv(grains.vx[g] - ux, grains.vz[g] - uz);
      kinetic += grains.mass[g] * dv * dv.transpose();
      fluct2 += dv.squaredNorm();
    }
  }
  Eigen::Matrix2d contact = Eigen::Matrix2d::Zero();
  for (std::size_t c = 0; c < contacts.ax.size(); ++c) {
    double frac = 0.0;
    for (const Box& b : region) {
      frac += SegmentFractionInside(b, contacts.ax[c], contacts.az[c], contacts.bx[c], contacts.bz[c]);
    }
    if (frac == 0.0) continue;
    const Eigen::Vector2d branch(contacts.ax[c] - contacts.bx[c], contacts.az[c] - contacts.bz[c]);
    const Eigen::Vector2d force(contacts.fx[c], contacts.fz[c]);
    contact += frac * branch * force.transpose();
  }
  // Symmetric for a static packing (torque balance); the kinetic part always.
  const Eigen::Matrix2d stress = (kinetic + 0.5 * (contact + contact.transpose())) / area;
  out[kPackingFraction] = disc_area / area;
  out[kTemperature] = n >= 2 ? fluct2 / (2.0 * n) : std::numeric_limits<double>::quiet_NaN();
  out[kStressXX] = stress(0, 0);
  out[kStressXZ] = stress(0, 1);
  out[kStressZZ] = stress(1, 1);
  out[kPressure] = 0.5 * stress.trace();
  return out;
}

std::array<Region, kRegionCount> RegionBoxes(const SceneDef& scene, double vessel_z) {
  const double dv = scene.vessel.width, rv = scene.vessel.wall_radius;
  const double rt = TubeDiscRadius(scene);
  const double xl = dv / 2 - scene.tube.dc / 2, xr = dv / 2 + scene.tube.dc / 2;
  const double hs = scene.tube.hs, top = hs + scene.measure.region_height;
  const double grain = scene.grains.shape == GrainShape::kDisc
                           ? 2.0 * scene.grains.disc_radius
                           : 2.0 * (scene.grains.centre_radius + 2.0 * scene.grains.ring_radius);
  const double floor = vessel_z + rv;
  std::array<Region, kRegionCount> r;
  r[kInside] = {Box{xl + rt, xr - rt, hs, top}};
  r[kOutside] = {Box{rv, xl - rt, hs, top}, Box{xr + rt, dv - rv, hs, top}};
  r[kMouth] = {Box{xl + rt, xr - rt, hs - grain, hs}};
  r[kBulk] = {Box{rv, dv - rv, floor, std::max(floor, hs - grain)}};
  return r;
}

}  // namespace vibrobed
