// The aggregate datasets bound to the Aggregate fields they hold, so that
// writing and reading them is one loop each and a missing binding is visible
// in one table.
#pragma once

#include <span>
#include <utility>

#include "vibrobed/archive/archive.hpp"

namespace vibrobed::archive {

std::span<const std::pair<const char*, double Aggregate::*>> AggregateF64Columns();
std::span<const std::pair<const char*, int Aggregate::*>> AggregateI32Columns();

}  // namespace vibrobed::archive
