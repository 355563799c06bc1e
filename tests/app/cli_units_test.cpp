// Pure functions of the campaign layer behind the CLI: the ETA estimator, the
// --where vocabulary (full keys, unambiguous short names) and the rerun --set
// key classes.
#include <gtest/gtest.h>

#include <cmath>

#include "progress.hpp"
#include "rerun_overrides.hpp"
#include "vibrobed/campaign/axis_text.hpp"
#include "where_filter.hpp"

namespace vibrobed::campaign {
namespace {

TEST(EtaEstimate, UnknownBeforeAnyCaseCompleted) {
  EtaInput in;
  in.pending_cost = 100;
  EXPECT_TRUE(std::isnan(EstimateEta(in)));
}

TEST(EtaEstimate, RemainingCostTimesMeasuredRateOverWorkers) {
  // 21 of 216 equal cases done at 10 s each, 2 workers each 5 s into a case:
  // 193 not started -> (193 * 10 + 2 * 5) / 2 = 970 s, not seconds.
  EtaInput in;
  in.pending_cost = 193;
  in.running = {{1.0, 5.0}, {1.0, 5.0}};
  in.done_cost = 21;
  in.done_wall_s = 210;
  in.workers = 2;
  EXPECT_DOUBLE_EQ(EstimateEta(in), 970.0);
}

TEST(EtaEstimate, RateIsPerUnitCostNotPerCase) {
  // Done: cost 100 in 50 s -> 0.5 s per unit; 1000 left on one worker: 500 s.
  EtaInput in;
  in.pending_cost = 1000;
  in.done_cost = 100;
  in.done_wall_s = 50;
  EXPECT_DOUBLE_EQ(EstimateEta(in), 500.0);
  in.workers = 4;
  EXPECT_DOUBLE_EQ(EstimateEta(in), 125.0);
}

TEST(EtaEstimate, NeverLessThanTheLongestRunningCaseNeeds) {
  EtaInput in;
  in.running = {{10.0, 2.0}, {1.0, 0.0}};
  in.done_cost = 1;
  in.done_wall_s = 1;
  in.workers = 4;
  EXPECT_DOUBLE_EQ(EstimateEta(in), 8.0);  // (8 + 1) / 4 < 8
  in.running = {{10.0, 20.0}};             // overran its estimate: nothing left, not negative
  EXPECT_DOUBLE_EQ(EstimateEta(in), 0.0);
}

// Minutes above 9 once lost their first digit ("10m21s" printed as "0m21s").
TEST(DurationText, SecondsMinutesAndHoursKeepEveryDigit) {
  EXPECT_EQ(FormatDuration(42.4), "42s");
  EXPECT_EQ(FormatDuration(187), "3m07s");
  EXPECT_EQ(FormatDuration(621), "10m21s");
  EXPECT_EQ(FormatDuration(2020), "33m40s");
  EXPECT_EQ(FormatDuration(3723), "1h02m03s");
  EXPECT_EQ(FormatDuration(-1), "?");
  EXPECT_EQ(FormatDuration(NAN), "?");
}

TEST(WhereVocabulary, ShortNameSharedByAnAxisAndABuiltinIsRefusedWithCandidates) {
  const WhereVocabulary v = CampaignWhereVocabulary({"grains.count", "contact.gamma"});
  try {
    WhereFilter f("gamma==1", v);
    FAIL() << "ambiguous 'gamma' was accepted";
  } catch (const WhereError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'gamma' is ambiguous"), std::string::npos) << what;
    EXPECT_NE(what.find("drive.gamma"), std::string::npos) << what;
    EXPECT_NE(what.find("contact.gamma"), std::string::npos) << what;
  }
}

TEST(WhereVocabulary, FullKeysAndUnambiguousShortNames) {
  const std::vector<std::string> axes = {"grains.count", "contact.gamma"};
  const WhereVocabulary v = CampaignWhereVocabulary(axes);
  // Case: drive Gamma 7, contact gamma 1, 150 grains.
  const CaseVariables c = CaseWhereVariables(axes, {150, 1}, 7, 3, 30, 0, 5, 2);
  EXPECT_TRUE(WhereFilter("drive.gamma == 7", v).Matches(c));
  EXPECT_FALSE(WhereFilter("drive.gamma == 1", v).Matches(c));
  EXPECT_TRUE(WhereFilter("contact.gamma==1 && count==150", v).Matches(c));
  EXPECT_FALSE(WhereFilter("contact.gamma==7", v).Matches(c));
  EXPECT_TRUE(WhereFilter("omega==3 && dc==30 && tube.dc==30 && status==done", v).Matches(c));
  EXPECT_THROW(WhereFilter("k==1", v), WhereError);
}

TEST(WhereVocabulary, AnAxisOnTheBuiltinKeyIsNotAmbiguous) {
  const std::vector<std::string> axes = {"drive.gamma", "tube.dc"};
  const WhereVocabulary v = CampaignWhereVocabulary(axes);
  const CaseVariables c = CaseWhereVariables(axes, {7, 18}, 7, 3, 18, 1, 3, 3);
  EXPECT_TRUE(WhereFilter("gamma==7 && dc==18 && replica==1 && status==failed", v).Matches(c));
  EXPECT_TRUE(WhereFilter("drive.gamma==5 || case==3", v).Matches(c));
}

// /grid/params stores a boolean or string axis value as its index: --where compares by value.
TEST(WhereVocabulary, BooleanAndStringAxesMatchByValue) {
  const std::vector<std::string> axes = {"tube.columns", "tube.walls"};
  const WhereVocabulary v =
      CampaignWhereVocabulary(axes, {{"tube.columns", {"true", "false"}}, {"tube.walls", {"discs", "flat"}}});
  const CaseVariables no_columns_flat = CaseWhereVariables(axes, {1, 1}, 7, 3, 30, 0, 3, 2);
  EXPECT_TRUE(WhereFilter("tube.columns==false", v).Matches(no_columns_flat));
  EXPECT_FALSE(WhereFilter("tube.columns==true", v).Matches(no_columns_flat));
  EXPECT_TRUE(WhereFilter("walls==\"flat\" && columns!=true", v).Matches(no_columns_flat));
  EXPECT_TRUE(WhereFilter("tube.walls==flat", v).Matches(no_columns_flat));
  EXPECT_TRUE(WhereFilter("tube.walls=='flat'", v).Matches(no_columns_flat));
  EXPECT_FALSE(WhereFilter("tube.walls==discs", v).Matches(CaseWhereVariables(axes, {0, 1}, 7, 3, 30, 0, 1, 2)));
  for (const char* bad : {"tube.columns==1", "tube.columns==maybe", "tube.walls==\"round\"", "tube.walls<flat",
                          "tube.walls==\"flat"}) {
    EXPECT_THROW(WhereFilter(bad, v), WhereError) << bad;
  }
  try {
    WhereFilter f("tube.columns==maybe", v);
    FAIL() << "a value not in the axis was accepted";
  } catch (const WhereError& e) {
    EXPECT_NE(std::string(e.what()).find("'maybe' is not a value of tube.columns (values: true, false)"),
              std::string::npos)
        << e.what();
  }
}

// A campaign's stored texts label its grid points: booleans and strings as written, numbers as {:g}.
TEST(AxisText, NonNumericValuesReadAsWrittenNumbersAsBefore) {
  const AxisTexts texts = {{"tube.walls", {"discs", "flat"}}, {"mixed", {"", "true"}}};
  EXPECT_EQ(AxisValueText(texts, "tube.walls", 1), "flat");
  EXPECT_EQ(AxisValueText(texts, "tube.walls", 2), "2");  // not an index of the axis: the number
  EXPECT_EQ(AxisValueText(texts, "mixed", 1), "true");
  EXPECT_EQ(AxisValueText(texts, "drive.gamma", 7.5), "7.5");
  EXPECT_EQ(AxisValueText({}, "tube.walls", 1), "1");  // campaign text unreadable: today's numbers
}

TEST(RerunOverrides, RunControlKeys) {
  EXPECT_TRUE(IsRunControlKey("run.wall_time_limit_s"));
  EXPECT_TRUE(IsRunControlKey("run.max_dt_fraction"));
  for (const char* physics : {"run.dt", "run.periods", "run.torn_strain", "drive.gamma", "contact.k", "run.seed"}) {
    EXPECT_FALSE(IsRunControlKey(physics)) << physics;
  }
}

}  // namespace
}  // namespace vibrobed::campaign
