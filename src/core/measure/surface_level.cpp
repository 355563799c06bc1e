#include "vibrobed/core/measure/surface_level.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "vibrobed/core/world.hpp"

namespace vibrobed {

double SurfaceHeight(std::vector<double>& heights, double m) {
  const double rank = (m + 1.0) / 2.0;  // 1-based fractional rank
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const auto hi = static_cast<std::size_t>(std::ceil(rank));
  if (lo < 1 || heights.size() < hi) return std::numeric_limits<double>::quiet_NaN();
  std::sort(heights.begin(), heights.end(), std::greater<>());
  const double f = rank - static_cast<double>(lo);
  return (1.0 - f) * heights[lo - 1] + f * heights[hi - 1];
}

double GrainsAcross(const SceneDef& scene, double width) {
  const double size =
      scene.grains.shape == GrainShape::kDisc ? 2 * scene.grains.disc_radius : 2 * scene.grains.centre_radius;
  return width / size;
}

SurfaceLevels MeasureSurfaceLevels(const SceneDef& scene, const std::vector<double>& x, const std::vector<double>& z) {
  SurfaceLevels levels;
  const double width = scene.vessel.width;
  if (!scene.tube.enabled) {
    std::vector<double> all(z);
    levels.z_outside = SurfaceHeight(all, GrainsAcross(scene, width));
    return levels;
  }
  std::vector<double> inside, outside;
  const double half = scene.tube.dc / 2;
  for (std::size_t g = 0; g < x.size(); ++g) {
    if (std::abs(x[g] - width / 2) < half && z[g] > scene.tube.hs) {
      inside.push_back(z[g]);
    } else {
      outside.push_back(z[g]);
    }
  }
  levels.z_inside = SurfaceHeight(inside, GrainsAcross(scene, scene.tube.dc));
  levels.z_outside = SurfaceHeight(outside, GrainsAcross(scene, width - scene.tube.dc));
  levels.delta_z = levels.z_inside - levels.z_outside;
  return levels;
}

SurfaceLevels MeasureSurfaceLevels(const World& world) {
  const ParticleArrays& p = world.particles();
  std::vector<double> x, z;
  x.reserve(world.grain_count());
  z.reserve(world.grain_count());
  for (std::size_t i = 0; i < p.size(); i += world.per_grain()) {
    x.push_back(p.x[i]);
    z.push_back(p.z[i]);
  }
  return MeasureSurfaceLevels(world.scene(), x, z);
}

}  // namespace vibrobed
