#include "column_bindings.hpp"

#include <map>
#include <set>
#include <string_view>
#include <type_traits>

#include "bed_columns.hpp"

namespace vibrobed::archive {
namespace {

// The [cases, n] shapes a CaseResult vector or array fills (the bed phases and the snapshots have their own writers).
bool IsResultRow(ColumnShape shape) {
  switch (shape) {
    case ColumnShape::kCasePeriods:
    case ColumnShape::kCaseWindow:
    case ColumnShape::kCaseFlow:
    case ColumnShape::kCaseOverlap:
    case ColumnShape::kCasePhases:
      return true;
    default:
      return false;
  }
}

// Whether a binding reads what the dataset stores: its element type, and one value
// per case or a row.
bool Fits(const Column& c, const ResultField& field) {
  return std::visit(
      [&c](auto get) {
        using V = std::invoke_result_t<decltype(get), const CaseResult&>;
        if constexpr (std::is_same_v<V, std::span<const double>>) {
          return c.type == ColumnType::kF64 && IsResultRow(c.shape);
        } else {
          const ColumnType want = std::is_same_v<V, double>         ? ColumnType::kF64
                                  : std::is_same_v<V, std::int64_t> ? ColumnType::kI64
                                  : std::is_same_v<V, std::int32_t> ? ColumnType::kI32
                                                                    : ColumnType::kU64;
          return c.type == want && c.shape == ColumnShape::kCases;
        }
      },
      field);
}

bool Fits(const Column& c, const AggregateField& field) {
  const ColumnType want = std::holds_alternative<double Aggregate::*>(field) ? ColumnType::kF64 : ColumnType::kI32;
  return c.type == want && c.shape == ColumnShape::kGrid;
}

}  // namespace

std::span<const char* const> CaseColumnsWrittenElsewhere() {
  static constexpr const char* kNames[] = {
      "cases/case_id",       "cases/grid_index",        "cases/replica",    "cases/seed",
      "cases/params",        "cases/gamma",             "cases/omega",      "cases/dc",
      "cases/status",        "cases/reason",            "cases/modified",   "cases/row_checksum",
      "cases/worker_rank",   "cases/host",              "cases/start_time", "cases/end_time",
      "cases/snapshot_time", "cases/snapshot_vessel_z", "cases/snapshot_x", "cases/snapshot_z",
      "cases/snapshot_vx",   "cases/snapshot_vz",
  };
  return kNames;
}

std::vector<std::string> BindingProblems(const std::vector<Column>& schema, std::span<const ResultColumn> results,
                                         std::span<const AggregateColumn> aggregates) {
  std::vector<std::string> problems;
  std::map<std::string_view, const Column*> by_name;
  for (const Column& c : schema) by_name[c.name] = &c;
  // Each name the tables bind, with the table that binds it.
  std::map<std::string_view, int> bound;
  auto bind = [&](std::string_view name, const char* table) {
    if (++bound[name] > 1) problems.push_back(std::string(name) + " is bound twice (last in " + table + ")");
    if (by_name.find(name) == by_name.end()) {
      problems.push_back(std::string(name) + " is bound (" + table + ") but is not a dataset of the schema");
    }
  };
  for (const ResultColumn& r : results) {
    bind(r.name, "ResultColumns");
    if (const auto it = by_name.find(r.name); it != by_name.end() && !Fits(*it->second, r.field)) {
      problems.push_back(std::string(r.name) + ": its ResultColumns binding does not read the dataset's type or shape");
    }
  }
  for (const AggregateColumn& a : aggregates) {
    bind(a.name, "AggregateColumns");
    if (const auto it = by_name.find(a.name); it != by_name.end() && !Fits(*it->second, a.field)) {
      problems.push_back(std::string(a.name) + ": its AggregateColumns binding does not read the dataset's type");
    }
  }
  for (const char* name : CaseColumnsWrittenElsewhere()) bind(name, "CaseColumnsWrittenElsewhere");
  for (const Column& c : BedColumns()) bind(c.name, "BedColumns");
  for (const Column& c : schema) {
    const std::string_view name = c.name;
    const bool bindable = name.starts_with("cases/") || name.starts_with("aggregates/");
    if (bindable && bound.find(name) == bound.end()) {
      problems.push_back(std::string(name) + " has no binding: add it to ResultColumns or AggregateColumns "
                         "(vibrobed/archive/bound_columns.hpp)");
    }
  }
  return problems;
}

}  // namespace vibrobed::archive
