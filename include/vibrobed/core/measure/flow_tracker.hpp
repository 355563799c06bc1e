// Convective flow between cells of the vessel frame (docs/MODEL.md §7.2).
//
// Every grain's cell is tracked at every step of the measurement window; each
// face a grain passes is a signed crossing. I = sum over faces of |net flux|,
// accumulated over the window.
#pragma once

#include <vector>

#include "vibrobed/core/measure/noise_floor.hpp"

namespace vibrobed {

class World;
struct SceneDef;

class FlowTracker {
 public:
  explicit FlowTracker(const SceneDef& scene);

  // Positions are grain centres in the vessel frame (x, z - z_v).
  void Begin(const std::vector<double>& x, const std::vector<double>& z);
  void Track(const std::vector<double>& x, const std::vector<double>& z);
  // Closes a period: I and gross crossings of that period, displacement field.
  void Strobe(const std::vector<double>& x, const std::vector<double>& z);

  void Begin(const World& world);
  void Track(const World& world);
  void Strobe(const World& world);

  int nx() const { return nx_; }
  int nz() const { return nz_; }
  double cell_size() const { return cell_; }
  // Net signed crossings: vertical faces [j * (nx - 1) + i] between cells i and
  // i + 1 of row j (+ rightwards); horizontal faces [j * nx + i] between rows j
  // and j + 1 of column i (+ upwards).
  const std::vector<long>& vertical_faces() const { return vertical_; }
  const std::vector<long>& horizontal_faces() const { return horizontal_; }
  double I() const;
  const std::vector<double>& I_per_period() const { return period_I_; }
  const std::vector<double>& gross_per_period() const { return period_gross_; }
  // I's floor from every face's nets of the closed periods and its gross crossings
  // (noise_floor.hpp). Faces are grouped by depth, kFloorGroupRows rows of cells a
  // group, vertical and horizontal apart: how caged a face's grains are depends on
  // the pressure above them, so faces of one depth share the shape of their noise.
  static constexpr std::size_t kFloorGroupRows = 2;
  NoiseFloor EstimateFloor() const;
  const std::vector<int>& face_group() const { return face_group_; }
  // Per closed period, every face's net, period-major: [p * faces + f], vertical faces first.
  const std::vector<int>& period_nets() const { return period_nets_; }
  std::size_t faces() const { return face_gross_.size(); }
  // Per cell [j * nx + i]: J = ((F_left + F_right) / 2, (F_bottom + F_top) / 2).
  void FlowField(std::vector<double>& jx, std::vector<double>& jz) const;
  // Per cell: sum of the strobe-to-strobe displacements of the grains that started there.
  const std::vector<double>& displacement_x() const { return disp_x_; }
  const std::vector<double>& displacement_z() const { return disp_z_; }

 private:
  void CellOf(double x, double z, int& i, int& j) const;
  // One grain's step: nothing unless it left its cell (the edges decide), else Cross.
  void TrackGrain(std::size_t g, double x, double z);
  void Cross(int g, int i, int j);
  static void VesselFrameCentres(const World& world, std::vector<double>& x, std::vector<double>& z);

  double cell_;
  int nx_, nz_;
  // Cell c of a row (column) holds exactly the x (z) in [edge[c], edge[c + 1])
  // that CellOf puts there, as far as the edges reach (cell_edges.hpp): a grain
  // inside its cell's edges is in that cell without a division.
  std::vector<double> edge_x_, edge_z_;
  std::vector<int> cell_i_, cell_j_;
  std::vector<long> vertical_, horizontal_;
  std::vector<long> period_vertical_, period_horizontal_;
  long period_gross_count_ = 0;
  // Per face, vertical faces first: gross crossings over the window, and the nets of
  // every closed period (4 bytes a face a period: 0.2 MB for the paper scene's 80-period window).
  std::vector<long> face_gross_;
  std::vector<int> period_nets_;
  std::vector<int> face_group_;
  std::vector<double> period_I_, period_gross_;
  std::vector<double> strobe_x_, strobe_z_;
  std::vector<double> disp_x_, disp_z_;
  std::vector<double> scratch_x_, scratch_z_;
};

}  // namespace vibrobed
