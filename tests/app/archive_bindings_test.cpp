// The schema table and the column bindings agree: every per-case and aggregate
// dataset is written from a binding (or named as written elsewhere), every binding
// names a dataset of its type, and a mismatch is reported by name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "bed_columns.hpp"
#include "column_bindings.hpp"
#include "schema.hpp"
#include "vibrobed/archive/bound_columns.hpp"

namespace vibrobed::archive {
namespace {

std::string Joined(const std::vector<std::string>& lines) {
  std::string all;
  for (const std::string& line : lines) all += "\n  " + line;
  return all;
}

bool Mentions(const std::vector<std::string>& problems, const std::string& what) {
  return std::any_of(problems.begin(), problems.end(),
                     [&](const std::string& p) { return p.find(what) != std::string::npos; });
}

TEST(ColumnBindings, EveryCaseAndAggregateColumnIsBoundAndEveryBindingIsAColumn) {
  const std::vector<std::string> problems = BindingProblems(Columns(), ResultColumns(), AggregateColumns());
  EXPECT_TRUE(problems.empty()) << Joined(problems);
  // Each dataset bound once: the tables' sizes add up to the schema's counts.
  std::size_t cases = 0, aggregates = 0;
  for (const Column& c : Columns()) {
    cases += std::string(c.name).starts_with("cases/");
    aggregates += std::string(c.name).starts_with("aggregates/");
  }
  EXPECT_EQ(AggregateColumns().size(), aggregates);
  EXPECT_EQ(ResultColumns().size() + CaseColumnsWrittenElsewhere().size() + BedColumns().size(), cases);
}

TEST(ColumnBindings, AColumnWithoutABindingIsNamed) {
  std::vector<Column> schema = Columns();
  schema.push_back({"cases/unbound_result", ColumnType::kF64, ColumnShape::kCases, "1", "test"});
  schema.push_back({"aggregates/unbound_mean", ColumnType::kF64, ColumnShape::kGrid, "1", "test"});
  const std::vector<std::string> problems = BindingProblems(schema, ResultColumns(), AggregateColumns());
  EXPECT_EQ(problems.size(), 2u) << Joined(problems);
  EXPECT_TRUE(Mentions(problems, "cases/unbound_result has no binding")) << Joined(problems);
  EXPECT_TRUE(Mentions(problems, "aggregates/unbound_mean has no binding")) << Joined(problems);
}

TEST(ColumnBindings, ABindingWithoutAColumnIsNamed) {
  std::vector<Column> schema = Columns();
  std::erase_if(schema, [](const Column& c) { return std::string(c.name) == "cases/delta_z_sem"; });
  const std::vector<std::string> problems = BindingProblems(schema, ResultColumns(), AggregateColumns());
  ASSERT_EQ(problems.size(), 1u) << Joined(problems);
  EXPECT_NE(problems[0].find("cases/delta_z_sem is bound (ResultColumns) but is not a dataset"), std::string::npos)
      << problems[0];
}

TEST(ColumnBindings, ADroppedBindingAndAWrongTypeAreNamed) {
  std::vector<ResultColumn> results(ResultColumns().begin(), ResultColumns().end());
  // The dt column read as an integer, and the state hash's binding gone.
  for (ResultColumn& r : results) {
    if (std::string(r.name) == "cases/dt") {
      r.field = +[](const CaseResult& c) -> std::int64_t { return c.steps; };
    }
  }
  std::erase_if(results, [](const ResultColumn& r) { return std::string(r.name) == "cases/state_hash"; });
  const std::vector<std::string> problems = BindingProblems(Columns(), results, AggregateColumns());
  EXPECT_EQ(problems.size(), 2u) << Joined(problems);
  EXPECT_TRUE(Mentions(problems, "cases/dt: its ResultColumns binding does not read the dataset's type"))
      << Joined(problems);
  EXPECT_TRUE(Mentions(problems, "cases/state_hash has no binding")) << Joined(problems);
}

TEST(ColumnBindings, ABindingTwiceIsNamed) {
  std::vector<AggregateColumn> aggregates(AggregateColumns().begin(), AggregateColumns().end());
  aggregates.push_back(aggregates.front());
  const std::vector<std::string> problems = BindingProblems(Columns(), ResultColumns(), aggregates);
  ASSERT_EQ(problems.size(), 1u) << Joined(problems);
  EXPECT_NE(problems[0].find(std::string(aggregates.front().name) + " is bound twice"), std::string::npos)
      << problems[0];
}

TEST(ColumnBindings, KeysAreTheNamesAfterTheGroup) {
  EXPECT_EQ(ColumnKey("cases/dt"), "dt");
  EXPECT_EQ(ColumnKey("aggregates/I_excess_mean"), "I_excess_mean");
}

}  // namespace
}  // namespace vibrobed::archive
