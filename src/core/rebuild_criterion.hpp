// The Verlet lists' displacement criterion (neighbour module): when must the
// mobile list, the vessel's wall list or the lab-fixed walls' list be rebuilt?
//
// Mobile pairs: with u_i = d_i - c for any common vector c (d_i the
// displacement since the build), |d_i - d_j| <= |u_i| + |u_j|, so no pair can
// come into contact unseen while the two largest |u| sum to less than the
// skin. c is the mean displacement of the previous check. The vessel's walls
// (vessel frame): a disc at rest in that frame, so each sub-particle may move
// a full skin relative to the vessel. The lab-fixed tube has its own list and
// a lab-frame criterion (a full skin), so the vessel's motion does not force
// full rebuilds.
//
// The scan is fused with the Verlet kick-drift (KickDriftCheck) so that the
// step's check reads the new positions while they are in registers.
#pragma once

#include <cstddef>

#include "vibrobed/core/neighbour_list.hpp"

namespace vibrobed {

// Which lists the criterion asks to rebuild (bit flags).
enum RebuildFlags : int { kRebuildNone = 0, kRebuildLabWalls = 1, kRebuildAll = 2 };

// Positions at the builds and the reference displacements of one scan.
struct DisplacementReference {
  const double* x_build = nullptr;  // at the last full build (mobile pairs, vessel walls)
  const double* z_build = nullptr;
  bool lab = false;                 // a lab-fixed walls' list is in use
  const double* x_lab = nullptr;  // at the lab-fixed walls' build (when `lab`)
  const double* z_lab = nullptr;
  double shift_x = 0.0, shift_z = 0.0;  // the common shift c
  double vessel_dz = 0.0;               // the vessel's displacement since the full build
};

// Largest squared displacements since the builds and the summed displacement.
DisplacementMaxima ScanDisplacements(std::size_t n, const double* x, const double* z,
                                     const DisplacementReference& ref);

// KickDrift (integrate.hpp) fused with ScanDisplacements of the new
// positions: the same arithmetic as the two.
DisplacementMaxima KickDriftCheck(std::size_t n, double dt, double h, double* x, double* z, double* vx, double* vz,
                                  double* vsx, double* vsz, const double* fx, const double* fz,
                                  const DisplacementReference& ref);

// The decision from the maxima. `skin` is the neighbour skin; `vessel_walls`:
// disc walls moving with the vessel are active; `lab_walls`: lab-fixed walls are.
int RebuildCriterion(const DisplacementMaxima& d, double skin, bool vessel_walls, bool lab_walls);

}  // namespace vibrobed
