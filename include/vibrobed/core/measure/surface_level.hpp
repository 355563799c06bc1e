// Surface levels inside and outside the tube and their difference (docs/MODEL.md §7.1).
#pragma once

#include <limits>
#include <vector>

namespace vibrobed {

class World;
struct SceneDef;

struct SurfaceLevels {
  double z_inside = std::numeric_limits<double>::quiet_NaN();
  double z_outside = std::numeric_limits<double>::quiet_NaN();
  double delta_z = std::numeric_limits<double>::quiet_NaN();  // z_inside - z_outside
};

// The height where the number of grains above equals m / 2: heights sorted
// descending, fractional rank (m + 1) / 2, linear interpolation. NaN when
// there are fewer grains than the rank needs. `heights` is reordered.
double SurfaceHeight(std::vector<double>& heights, double m);

// Grains across a section of the given width: width / (2 Rc).
double GrainsAcross(const SceneDef& scene, double width);

// From grain centres in the lab frame. Without a tube, z_outside pools every
// grain with m = Dv / 2Rc and the other two stay NaN.
SurfaceLevels MeasureSurfaceLevels(const World& world);

// Same rule on explicit grain-centre positions (used by tests of hand-built beds).
SurfaceLevels MeasureSurfaceLevels(const SceneDef& scene, const std::vector<double>& x, const std::vector<double>& z);

}  // namespace vibrobed
