// The check that ties the schema table (schema.hpp) to the bound tables
// (vibrobed/archive/bound_columns.hpp): every per-case and aggregate dataset is
// written from a binding, and every binding names a dataset of its type.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "schema.hpp"
#include "vibrobed/archive/bound_columns.hpp"

namespace vibrobed::archive {

// The per-case datasets not taken from a CaseResult field: the plan (Create), the
// commit (WriteStatus, WriteModified, the row checksum), the attempt (WriteRunning
// and WriteResult's arguments) and the snapshots (Snapshot's members).
std::span<const char* const> CaseColumnsWrittenElsewhere();

// One line per mismatch between `schema`'s cases/ and aggregates/ datasets and the
// bound tables (the bed measurements' columns, bed_columns.hpp, are bound by
// construction); empty when they agree.
std::vector<std::string> BindingProblems(const std::vector<Column>& schema, std::span<const ResultColumn> results,
                                         std::span<const AggregateColumn> aggregates);

}  // namespace vibrobed::archive
