// The archive's dataset table: names, types, shapes, units and descriptions.
// docs/ARCHIVE.md is the human-readable copy; keep both in step.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace vibrobed::archive {

enum class ColumnType { kF64, kI64, kI32, kU64, kReason, kHost, kCommand, kKind };

enum class ColumnShape {
  kCases,               // [cases]
  kCaseAxes,            // [cases, axes]
  kCasePeriods,         // [cases, max_periods]
  kCaseWindow,          // [cases, max_window]
  kCaseFlow,            // [cases, nz, nx]
  kCaseOverlap,         // [cases, 6]
  kCasePhases,          // [cases, 8]
  kCaseFrames,          // [cases, frames]
  kCaseFrameParticles,  // [cases, frames, sub_particles]
  kGrid,                // [grid_points]
  kGridAxes,            // [grid_points, axes]
  kAttempts,            // [attempts], extensible
  kRuns,                // [runs], extensible
  kAdaptive,            // [adaptive_rounds, grid_points], only in adaptive campaigns
  kCaseMeasurePhases,   // [cases, kMaxMeasurePhases] (bed_columns.hpp)
};

struct Column {
  const char* name;
  ColumnType type;
  ColumnShape shape;
  const char* units;
  const char* description;
  int since = 1;  // first schema version with this dataset (older archives read it as missing)
  // An "enum" column's codes and names ("0 pending\n1 running..."), stored as
  // its attribute 'enum', so that readers take them from the file; or nullptr.
  std::string (*enum_text)() = nullptr;
};

// Every dataset of the archive (snapshot ones only when frames > 0, /adaptive only
// in adaptive campaigns, and none newer than the file's schema version).
const std::vector<Column>& Columns();
// The entry of dataset `name` (std::logic_error if the table has none).
const Column& FindColumn(std::string_view name);

}  // namespace vibrobed::archive
