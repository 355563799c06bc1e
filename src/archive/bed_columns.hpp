// The bed measurements' datasets (core/measure/bed_measures.hpp), bound to
// BedScalars(): per named scalar its window mean, its sem and its per-phase
// means. New in schema version 3; written only for cases that measured them.
#pragma once

#include <functional>
#include <vector>

#include "schema.hpp"
#include "vibrobed/core/case_result.hpp"

namespace vibrobed::archive {

inline constexpr int kBedColumnsSince = 3;

const std::vector<Column>& BedColumns();

// Calls scalar(name, value) and row(name, values) for every bed dataset of a
// case that measured something (r.bed.phases > 0); nothing otherwise.
void ForEachBedValue(const CaseResult& r, const std::function<void(const char*, double)>& scalar,
                     const std::function<void(const char*, const std::vector<double>&)>& row);

}  // namespace vibrobed::archive
