#include "column_storage.hpp"

#include <algorithm>

#include "vibrobed/core/case_result.hpp"

namespace vibrobed::archive {

hid_t NativeType(ColumnType type) {
  switch (type) {
    case ColumnType::kF64:
      return H5T_NATIVE_DOUBLE;
    case ColumnType::kI64:
      return H5T_NATIVE_INT64;
    case ColumnType::kI32:
      return H5T_NATIVE_INT32;
    case ColumnType::kU64:
      return H5T_NATIVE_UINT64;
    default:
      return -1;
  }
}

std::size_t StringSize(ColumnType type) {
  switch (type) {
    case ColumnType::kReason:
      return kReasonLength;
    case ColumnType::kHost:
      return kHostLength;
    case ColumnType::kCommand:
      return kCommandLength;
    case ColumnType::kKind:
      return 16;
    default:
      return 0;
  }
}

std::vector<hsize_t> DimsOf(ColumnShape shape, const Layout& l) {
  const auto n = static_cast<hsize_t>(l.cases);
  const auto axes = static_cast<hsize_t>(std::max<std::size_t>(1, l.axis_keys.size()));
  switch (shape) {
    case ColumnShape::kCases:
      return {n};
    case ColumnShape::kCaseAxes:
      return {n, axes};
    case ColumnShape::kCasePeriods:
      return {n, static_cast<hsize_t>(l.max_periods)};
    case ColumnShape::kCaseWindow:
      return {n, static_cast<hsize_t>(l.max_window)};
    case ColumnShape::kCaseFlow:
      return {n, static_cast<hsize_t>(l.flow_nz), static_cast<hsize_t>(l.flow_nx)};
    case ColumnShape::kCaseOverlap:
      return {n, static_cast<hsize_t>(kPairClassCount)};
    case ColumnShape::kCasePhases:
      return {n, static_cast<hsize_t>(Phase::kCount)};
    case ColumnShape::kCaseFrames:
      return {n, static_cast<hsize_t>(l.snapshot_frames)};
    case ColumnShape::kCaseFrameParticles:
      return {n, static_cast<hsize_t>(l.snapshot_frames), static_cast<hsize_t>(l.sub_particles)};
    case ColumnShape::kGrid:
      return {static_cast<hsize_t>(l.grid_points)};
    case ColumnShape::kGridAxes:
      return {static_cast<hsize_t>(l.grid_points), axes};
    case ColumnShape::kAttempts:
      return {static_cast<hsize_t>(l.attempt_capacity)};
    case ColumnShape::kRuns:
      return {1};
    case ColumnShape::kAdaptive:
      return {static_cast<hsize_t>(l.adaptive_rounds), static_cast<hsize_t>(l.grid_points)};
    case ColumnShape::kCaseMeasurePhases:
      return {n, static_cast<hsize_t>(kMaxMeasurePhases)};
  }
  return {n};
}

bool IsSnapshot(ColumnShape shape) {
  return shape == ColumnShape::kCaseFrames || shape == ColumnShape::kCaseFrameParticles;
}
bool IsPresent(const Column& column, const Layout& l) {
  if (IsSnapshot(column.shape) && l.snapshot_frames == 0) return false;
  if (column.shape == ColumnShape::kAdaptive && l.adaptive_rounds == 0) return false;
  return column.since <= l.schema_version;
}

bool IsExtensible(ColumnShape shape) { return shape == ColumnShape::kAttempts || shape == ColumnShape::kRuns; }

H5Handle TypeOf(ColumnType type) {
  if (const std::size_t size = StringSize(type)) return StringType(size);
  return {Check(H5Tcopy(NativeType(type)), "H5Tcopy"), H5Tclose};
}

}  // namespace vibrobed::archive
