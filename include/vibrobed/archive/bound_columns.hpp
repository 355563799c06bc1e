// The archive's per-case result datasets and its aggregate datasets, each bound
// to the CaseResult or Aggregate field it holds. These tables are the only list
// of them: Archive::WriteResult, the aggregate reader and writer, and the JSON of
// `vibrobed run --json` and `vibrobed status --json` are loops over them, and the
// schema table refuses a column that has no binding (and a binding without a column).
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <variant>

#include "vibrobed/archive/archive.hpp"
#include "vibrobed/core/case_result.hpp"

namespace vibrobed::archive {

// How a per-case dataset's row is read from a CaseResult, by the dataset's element
// type: one value per case, or a row of doubles (its first entries; an empty row is
// left unwritten).
using ResultField =
    std::variant<double (*)(const CaseResult&), std::int64_t (*)(const CaseResult&),
                 std::int32_t (*)(const CaseResult&), std::uint64_t (*)(const CaseResult&),
                 std::span<const double> (*)(const CaseResult&)>;

// Where `vibrobed run --json` shows a result column: the run's counts and timing,
// the measurements, the monitors (under "monitors"), the step profile; or nowhere.
enum class SummaryGroup { kNone, kRun, kMeasures, kMonitors, kProfile };

struct ResultColumn {
  const char* name;  // "cases/...": its key in JSON is the part after the group
  ResultField field;
  SummaryGroup summary = SummaryGroup::kNone;
  // A row the summary shows as an object: one name per entry (else empty).
  std::span<const std::string_view> labels = {};
};

// Every per-case dataset whose row WriteResult takes from the CaseResult, in the
// order `run --json` shows them (the bed measurements have their own table).
std::span<const ResultColumn> ResultColumns();

using AggregateField = std::variant<double Aggregate::*, int Aggregate::*>;

struct AggregateColumn {
  const char* name;  // "aggregates/..."
  AggregateField field;
};

// Every /aggregates dataset, in the order `status --json` shows them.
std::span<const AggregateColumn> AggregateColumns();

// A column's key in JSON: its name after the group ("cases/dt" -> "dt").
std::string_view ColumnKey(std::string_view name);

}  // namespace vibrobed::archive
