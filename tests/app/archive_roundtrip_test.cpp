// The archive round trip: every field of a CaseResult, the attempts, runs and
// aggregates written through the Archive API come back bit for bit; rows never
// written keep their fill values; every dataset describes itself (units,
// description).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "archive_test_data.hpp"
#include "vibrobed/archive/archive.hpp"

namespace vibrobed::archive {
namespace {

class ArchiveRoundTrip : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    path_ = dir_->File("roundtrip.h5");
    Archive a = Archive::Create(path_, MPI_COMM_SELF, TestLayout(), TestProvenance(), TestPlans(), TestGrid());
    const std::int64_t run0 = a.ReserveRows(2);
    ASSERT_EQ(run0, 0);
    a.WriteRun(run0, kRun0);

    // Case 1: the full lifecycle of a done case.
    a.WriteRunning(kWritten, 2, "host-a", kAttemptDone.start_time);
    a.WriteAttempt(0, {kWritten, 0, static_cast<int>(CaseStatus::kRunning), "", 2, "host-a", kAttemptDone.start_time,
                       kNaN, kNaN, kNaN});
    a.WriteResult(kWritten, TestResult(), 0, "host-a", kAttemptDone.start_time, kAttemptDone.end_time);
    a.WriteAttempt(0, kAttemptDone);
    a.WriteStatus(kWritten, CaseStatus::kDone, "");

    // Case 2: started, then failed before it produced a result.
    a.WriteRunning(kRunning, 1, "host-b", kAttemptFailed.start_time);
    a.WriteAttempt(1, kAttemptFailed);
    a.WriteAttemptOutcome(1, static_cast<int>(CaseStatus::kFailed), kFailReason);
    a.WriteStatus(kRunning, CaseStatus::kFailed, kFailReason);

    // A second invocation: more attempt rows than the capacity, a second run row.
    const std::int64_t run1 = a.ReserveRows(kAttemptCapacity + 6);
    ASSERT_EQ(run1, 1);
    a.WriteRun(run1, kRun1);
    a.WriteAggregates(TestAggregates());
    a.Flush();
    a.Close();
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  static TempDir* dir_;
  static std::string path_;
};
TempDir* ArchiveRoundTrip::dir_ = nullptr;
std::string ArchiveRoundTrip::path_;

TEST_F(ArchiveRoundTrip, LayoutAndRootAttributes) {
  const Archive a = Archive::OpenReadOnly(path_);
  const Layout& l = a.layout();
  EXPECT_EQ(l.cases, kCases);
  EXPECT_EQ(l.grid_points, kGridPoints);
  EXPECT_EQ(l.replicas, 1);
  EXPECT_EQ(l.axis_keys, (std::vector<std::string>{"drive.gamma", "tube.dc"}));
  EXPECT_EQ(l.max_periods, kPeriods);
  EXPECT_EQ(l.max_window, kWindow);
  EXPECT_EQ(l.flow_nx, kFlowNx);
  EXPECT_EQ(l.flow_nz, kFlowNz);
  EXPECT_EQ(l.snapshot_frames, kFrames);
  EXPECT_EQ(l.sub_particles, kSubs);
  EXPECT_EQ(a.path(), path_);
  EXPECT_EQ(a.RootAttribute("format"), kFormatName);
  EXPECT_EQ(a.RootAttribute("campaign_name"), "roundtrip");
  EXPECT_EQ(a.RootAttribute("axes"), "drive.gamma\ntube.dc");
  EXPECT_EQ(a.RootAttribute("campaign_seed"), "18446744073709551557");
  EXPECT_THROW(a.RootAttribute("no_such_attribute"), ArchiveError);

  RawFile f(path_);
  EXPECT_EQ(f.IntAttribute(".", "schema_version"), kSchemaVersion);
  EXPECT_EQ(f.IntAttribute(".", "cases"), kCases);
  EXPECT_EQ(f.IntAttribute(".", "grid_points"), kGridPoints);
  EXPECT_EQ(f.IntAttribute(".", "sub_particles"), kSubs);
  EXPECT_EQ(f.StringAttribute("provenance", "git_commit"), TestProvenance().git_commit);
  EXPECT_EQ(f.IntAttribute("provenance", "git_dirty"), 1);
  EXPECT_EQ(f.StringAttribute("provenance", "compiler"), "test-cc 1.0");
  EXPECT_EQ(f.StringAttribute("provenance", "mpi_version"), "test-mpi");
  EXPECT_EQ(f.StringAttribute("provenance", "hdf5_version"), "test-hdf5");
  EXPECT_FALSE(f.StringAttribute("provenance", "created").empty());
}

TEST_F(ArchiveRoundTrip, ProvenanceTexts) {
  const Archive a = Archive::OpenReadOnly(path_);
  EXPECT_EQ(a.ReadString("provenance/campaign_text"), TestProvenance().campaign_text);
  EXPECT_EQ(a.ReadString("provenance/scene_text"), TestProvenance().scene_text);
  EXPECT_THROW(a.ReadString("provenance/no_such_text"), ArchiveError);
}

TEST_F(ArchiveRoundTrip, PlanColumns) {
  const Archive a = Archive::OpenReadOnly(path_);
  const std::vector<CasePlan> plans = TestPlans();
  RawFile f(path_);
  EXPECT_EQ(f.Read<std::int64_t>("cases/case_id", H5T_NATIVE_INT64), (std::vector<std::int64_t>{0, 1, 2}));
  EXPECT_EQ(f.Read<std::int64_t>("cases/grid_index", H5T_NATIVE_INT64), (std::vector<std::int64_t>{0, 1, 2}));
  EXPECT_EQ(f.Read<std::int32_t>("cases/replica", H5T_NATIVE_INT32), (std::vector<std::int32_t>{0, 0, 0}));
  const auto seeds = f.Read<std::uint64_t>("cases/seed", H5T_NATIVE_UINT64);
  ASSERT_EQ(seeds.size(), 3u);
  std::vector<double> gamma, omega, dc, params;
  for (int c = 0; c < kCases; ++c) {
    EXPECT_EQ(seeds[c], plans[c].seed);
    gamma.push_back(plans[c].gamma);
    omega.push_back(plans[c].omega);
    dc.push_back(plans[c].dc);
    params.insert(params.end(), plans[c].params.begin(), plans[c].params.end());
  }
  EXPECT_EQ(Bits(a.ReadColumn("cases/gamma")), Bits(gamma));
  EXPECT_EQ(Bits(a.ReadColumn("cases/omega")), Bits(omega));
  EXPECT_EQ(Bits(a.ReadColumn("cases/dc")), Bits(dc));
  EXPECT_EQ(Bits(a.ReadColumn("cases/params")), Bits(params));
  std::vector<double> grid;
  for (const auto& g : TestGrid()) grid.insert(grid.end(), g.begin(), g.end());
  EXPECT_EQ(Bits(a.ReadColumn("grid/params")), Bits(grid));
  EXPECT_EQ(f.StringAttribute("cases/params", "units"), "scene units");
}

TEST_F(ArchiveRoundTrip, ScalarResultColumns) {
  const Archive a = Archive::OpenReadOnly(path_);
  const CaseResult r = TestResult();
  // Case 0 never written: NaN; case 1: the value; case 2 (failed without a result): NaN.
  auto expect_f64 = [&](const char* name, double v) {
    EXPECT_EQ(Bits(a.ReadColumn(name)), Bits(std::vector<double>{kNaN, v, kNaN})) << name;
  };
  expect_f64("cases/end_time", kAttemptDone.end_time);
  expect_f64("cases/wall_s", r.wall_s);
  expect_f64("cases/timed_wall_s", r.timed_wall_s);
  expect_f64("cases/dt", r.dt);
  expect_f64("cases/sub_particle_steps_per_s", r.sub_particle_steps_per_s);
  expect_f64("cases/final_kinetic_energy", r.final_kinetic_energy);
  expect_f64("cases/initial_delta_z", r.initial_delta_z);
  expect_f64("cases/delta_z_mean", r.delta_z_mean);
  expect_f64("cases/delta_z_sem", r.delta_z_sem);
  expect_f64("cases/z_outside_mean", r.z_outside_mean);
  expect_f64("cases/I", r.I);
  expect_f64("cases/I_per_period", r.I_per_period);
  expect_f64("cases/max_spring_strain", r.monitors.max_spring_strain);
  expect_f64("cases/mean_tunnelling", r.monitors.mean_tunnelling);
  expect_f64("cases/energy_residual", r.monitors.energy_residual);
  // start_time: WriteRunning wrote it for case 2 too.
  EXPECT_EQ(Bits(a.ReadColumn("cases/start_time")),
            Bits(std::vector<double>{kNaN, kAttemptDone.start_time, kAttemptFailed.start_time}));

  RawFile f(path_);
  auto expect_i64 = [&](const char* name, std::int64_t v) {
    EXPECT_EQ(f.Read<std::int64_t>(name, H5T_NATIVE_INT64), (std::vector<std::int64_t>{-1, v, -1})) << name;
  };
  expect_i64("cases/steps", r.steps);
  expect_i64("cases/settle_steps", r.settle_steps);
  expect_i64("cases/fail_step", r.fail_step);
  expect_i64("cases/containment_activations", r.monitors.containment_activations);
  expect_i64("cases/neighbour_builds", r.monitors.neighbour_builds);
  auto expect_i32 = [&](const char* name, std::int32_t v) {
    EXPECT_EQ(f.Read<std::int32_t>(name, H5T_NATIVE_INT32), (std::vector<std::int32_t>{-1, v, -1})) << name;
  };
  expect_i32("cases/delta_z_samples", r.delta_z_samples);
  expect_i32("cases/window_periods", r.window_periods);
  expect_i32("cases/max_grains_outside", r.monitors.max_grains_outside);
  expect_i32("cases/max_tunnelling", r.monitors.max_tunnelling);
  expect_i32("cases/max_below_bottom", r.monitors.max_below_bottom);
  expect_i32("cases/max_folded_grains", r.monitors.max_folded_grains);
  // The worker rank of WriteResult (0) replaced WriteRunning's (2) for case 1.
  EXPECT_EQ(f.Read<std::int32_t>("cases/worker_rank", H5T_NATIVE_INT32), (std::vector<std::int32_t>{-1, 0, 1}));
  EXPECT_EQ(f.Strings("cases/host"), (std::vector<std::string>{"", "host-a", "host-b"}));
  // The state hash: full 64 bits (fill 0).
  EXPECT_EQ(a.ReadStateHashes(), (std::vector<std::uint64_t>{0, r.state_hash, 0}));
  // ReadColumn converts integer columns exactly where they fit a double.
  EXPECT_EQ(a.ReadColumn("cases/steps"), (std::vector<double>{-1.0, static_cast<double>(r.steps), -1.0}));
}

TEST_F(ArchiveRoundTrip, StatusAndSummary) {
  const Archive a = Archive::OpenReadOnly(path_);
  EXPECT_EQ(a.ReadStatus(), (std::vector<int>{0, 2, 3}));
  const CaseSummary s = a.ReadSummary();
  EXPECT_EQ(s.status, (std::vector<int>{0, 2, 3}));
  EXPECT_EQ(s.grid_index, (std::vector<std::int64_t>{0, 1, 2}));
  EXPECT_EQ(s.replica, (std::vector<int>{0, 0, 0}));
  EXPECT_EQ(Bits(s.delta_z_mean), Bits(std::vector<double>{kNaN, TestResult().delta_z_mean, kNaN}));
  EXPECT_EQ(Bits(s.I), Bits(std::vector<double>{kNaN, TestResult().I, kNaN}));
  EXPECT_EQ(s.reason, (std::vector<std::string>{"", "", kFailReason}));
  ASSERT_EQ(s.params.size(), 3u);
  for (int c = 0; c < kCases; ++c) EXPECT_EQ(Bits(s.params[c]), Bits(TestPlans()[c].params)) << c;
}

// Every committed row (done, or failed without a result) carries the checksum
// of its contents; an uncommitted one none. A changed value, or a status
// changed away from done, makes exactly that row mismatch.
TEST_F(ArchiveRoundTrip, RowChecksums) {
  {
    const Archive a = Archive::OpenReadOnly(path_);
    ASSERT_TRUE(a.HasRowChecksums());
    EXPECT_TRUE(a.CorruptRows().empty());
    const std::vector<std::uint64_t> sums = a.RowChecksums(0, kCases, nullptr);
    EXPECT_NE(sums[1], sums[2]);
  }
  auto damaged = [&](const char* dataset, const void* value, hid_t type, std::int64_t row) {
    const std::string copy = dir_->File(std::string("damaged_") + std::to_string(row) + ".h5");
    fs::copy_file(path_, copy, fs::copy_options::overwrite_existing);
    const hid_t f = H5Fopen(copy.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t ds = H5Dopen2(f, dataset, H5P_DEFAULT);
    const hid_t space = H5Dget_space(ds);
    const hsize_t start[1] = {static_cast<hsize_t>(row)}, count[1] = {1};
    H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
    const hid_t mem = H5Screate_simple(1, count, nullptr);
    EXPECT_GE(H5Dwrite(ds, type, mem, space, H5P_DEFAULT, value), 0);
    H5Sclose(mem);
    H5Sclose(space);
    H5Dclose(ds);
    H5Fclose(f);
    return Archive::OpenReadOnly(copy).CorruptRows();
  };
  const double other = TestResult().delta_z_mean + 1e-12;
  EXPECT_EQ(damaged("cases/delta_z_mean", &other, H5T_NATIVE_DOUBLE, kWritten), (std::vector<std::int64_t>{1}));
  const std::int32_t pending = 0;
  EXPECT_EQ(damaged("cases/status", &pending, H5T_NATIVE_INT32, kWritten), (std::vector<std::int64_t>{1}));
  const std::int32_t done = 2;
  EXPECT_EQ(damaged("cases/status", &done, H5T_NATIVE_INT32, kRunning), (std::vector<std::int64_t>{2}));
  const double plan = 99.0;  // a plan column is covered too
  EXPECT_EQ(damaged("cases/gamma", &plan, H5T_NATIVE_DOUBLE, kWritten), (std::vector<std::int64_t>{1}));
  EXPECT_EQ(damaged("cases/gamma", &plan, H5T_NATIVE_DOUBLE, 0), (std::vector<std::int64_t>{}));  // pending: none
}

TEST_F(ArchiveRoundTrip, SeriesAndFlowRows) {
  const Archive a = Archive::OpenReadOnly(path_);
  const CaseResult r = TestResult();
  struct Series {
    const char* name;
    std::vector<double> values;
    std::size_t width;
  };
  std::vector<double> overlap(r.monitors.max_overlap.begin(), r.monitors.max_overlap.end());
  std::vector<double> profile(r.profile.seconds.begin(), r.profile.seconds.end());
  const std::vector<Series> series = {
      {"cases/strobe_time", r.strobe_time, kPeriods},
      {"cases/z_inside", r.z_inside, kPeriods},
      {"cases/z_outside", r.z_outside, kPeriods},
      {"cases/delta_z", r.delta_z, kPeriods},
      {"cases/I_period", r.I_period, kWindow},
      {"cases/gross_period", r.gross_period, kWindow},
      {"cases/flow_jx", r.flow_jx, kFlowNx * kFlowNz},
      {"cases/flow_jz", r.flow_jz, kFlowNx * kFlowNz},
      {"cases/displacement_x", r.displacement_x, kFlowNx * kFlowNz},
      {"cases/displacement_z", r.displacement_z, kFlowNx * kFlowNz},
      {"cases/max_overlap", overlap, kPairClassCount},
      {"cases/profile_s", profile, static_cast<std::size_t>(Phase::kCount)},
  };
  for (const Series& s : series) {
    const std::vector<double> flat = a.ReadColumn(s.name);
    ASSERT_EQ(flat.size(), kCases * s.width) << s.name;
    EXPECT_EQ(Bits(Row(flat, 0, s.width)), Bits(AllNaN(s.width))) << s.name;
    EXPECT_EQ(Bits(Row(flat, 1, s.width)), Bits(Padded(s.values, s.width))) << s.name;
    EXPECT_EQ(Bits(Row(flat, 2, s.width)), Bits(AllNaN(s.width))) << s.name;
  }
  // -0.0 and a denormal survive.
  EXPECT_EQ(Bits(a.ReadColumn("cases/z_outside")[kPeriods]), Bits(-0.0));
  EXPECT_EQ(a.ReadColumn("cases/delta_z")[kPeriods + 1], std::numeric_limits<double>::denorm_min());
  RawFile f(path_);
  EXPECT_EQ(f.Dims("cases/flow_jx"), (std::vector<hsize_t>{kCases, kFlowNz, kFlowNx}));
  EXPECT_EQ(f.Dims("cases/strobe_time"), (std::vector<hsize_t>{kCases, kPeriods}));
}

TEST_F(ArchiveRoundTrip, Snapshots) {
  const Archive a = Archive::OpenReadOnly(path_);
  const CaseResult r = TestResult();
  std::vector<double> times, vessel;
  for (const Snapshot& s : r.snapshots) {
    times.push_back(s.time);
    vessel.push_back(s.vessel_z);
  }
  const auto t = a.ReadColumn("cases/snapshot_time");
  EXPECT_EQ(Bits(Row(t, 0, kFrames)), Bits(AllNaN(kFrames)));
  EXPECT_EQ(Bits(Row(t, 1, kFrames)), Bits(times));
  EXPECT_EQ(Bits(Row(t, 2, kFrames)), Bits(AllNaN(kFrames)));
  EXPECT_EQ(Bits(Row(a.ReadColumn("cases/snapshot_vessel_z"), 1, kFrames)), Bits(vessel));
  const std::size_t per_case = kFrames * kSubs;
  for (const auto& [name, member] :
       {std::pair{"cases/snapshot_x", &Snapshot::x}, std::pair{"cases/snapshot_z", &Snapshot::z},
        std::pair{"cases/snapshot_vx", &Snapshot::vx}, std::pair{"cases/snapshot_vz", &Snapshot::vz}}) {
    const auto flat = a.ReadColumn(name);
    ASSERT_EQ(flat.size(), kCases * per_case) << name;
    std::vector<double> expected;
    for (const Snapshot& s : r.snapshots) {
      const auto row = Padded(s.*member, kSubs);
      expected.insert(expected.end(), row.begin(), row.end());
    }
    EXPECT_EQ(Bits(Row(flat, 0, per_case)), Bits(AllNaN(per_case))) << name;
    EXPECT_EQ(Bits(Row(flat, 1, per_case)), Bits(expected)) << name;
    EXPECT_EQ(Bits(Row(flat, 2, per_case)), Bits(AllNaN(per_case))) << name;
  }
  RawFile f(path_);
  EXPECT_EQ(f.Dims("cases/snapshot_x"), (std::vector<hsize_t>{kCases, kFrames, kSubs}));
}

TEST_F(ArchiveRoundTrip, AttemptsAndRuns) {
  const Archive a = Archive::OpenReadOnly(path_);
  // ReserveRows(kAttemptCapacity + 6) with 2 rows used grew the table to 12 rows.
  EXPECT_EQ(a.attempt_rows(), 2 + kAttemptCapacity + 6);
  EXPECT_EQ(a.run_rows(), 2);
  EXPECT_EQ(a.FirstFreeAttempt(), 2);
  std::vector<std::int64_t> ids(static_cast<std::size_t>(a.attempt_rows()), -1);
  ids[0] = kWritten;
  ids[1] = kRunning;
  EXPECT_EQ(a.ReadAttemptCaseIds(), ids);
  std::vector<int> outcomes(ids.size(), -1);
  outcomes[0] = 2;
  outcomes[1] = 3;
  EXPECT_EQ(a.ReadAttemptOutcomes(), outcomes);

  RawFile f(path_);
  auto run = f.Read<std::int32_t>("attempts/run", H5T_NATIVE_INT32);
  ASSERT_EQ(run.size(), ids.size());
  EXPECT_EQ(run[0], 0);
  EXPECT_EQ(run[1], 1);
  EXPECT_EQ(run[2], -1);
  auto rank = f.Read<std::int32_t>("attempts/worker_rank", H5T_NATIVE_INT32);
  EXPECT_EQ(rank[0], 0);
  EXPECT_EQ(rank[5], -1);
  auto reason = f.Strings("attempts/reason");
  EXPECT_EQ(reason[0], "");
  EXPECT_EQ(reason[1], kFailReason);
  auto host = f.Strings("attempts/host");
  EXPECT_EQ(host[0], "host-a");
  EXPECT_EQ(host[1], "host-b");
  EXPECT_EQ(host[2], "");
  auto start = f.Read<double>("attempts/start_time", H5T_NATIVE_DOUBLE);
  auto end = f.Read<double>("attempts/end_time", H5T_NATIVE_DOUBLE);
  auto wall = f.Read<double>("attempts/wall_s", H5T_NATIVE_DOUBLE);
  EXPECT_EQ(Bits(start[0]), Bits(kAttemptDone.start_time));
  EXPECT_EQ(Bits(end[0]), Bits(kAttemptDone.end_time));
  EXPECT_EQ(Bits(wall[0]), Bits(kAttemptDone.wall_s));
  EXPECT_EQ(Bits(start[1]), Bits(kAttemptFailed.start_time));
  EXPECT_TRUE(std::isnan(end[1]));
  EXPECT_TRUE(std::isnan(start[7]));  // a row added by ReserveRows
  auto write = f.Read<double>("attempts/write_s", H5T_NATIVE_DOUBLE);
  EXPECT_EQ(Bits(write[0]), Bits(kAttemptDone.write_s));
  EXPECT_EQ(Bits(write[1]), Bits(kAttemptFailed.write_s));  // WriteAttemptOutcome leaves it alone
  EXPECT_TRUE(std::isnan(write[2]));
  EXPECT_TRUE(std::isnan(write[9]));

  EXPECT_EQ(f.Strings("runs/kind"), (std::vector<std::string>{"sweep", "rerun"}));
  EXPECT_EQ(f.Strings("runs/command"), (std::vector<std::string>{kRun0.command, kRun1.command}));
  EXPECT_EQ(f.Strings("runs/git_commit"), (std::vector<std::string>{kRun0.git_commit, kRun1.git_commit}));
  EXPECT_EQ(Bits(f.Read<double>("runs/start_time", H5T_NATIVE_DOUBLE)),
            Bits(std::vector<double>{kRun0.start_time, kRun1.start_time}));
  EXPECT_EQ(Bits(f.Read<double>("runs/end_time", H5T_NATIVE_DOUBLE)),
            Bits(std::vector<double>{kRun0.end_time, kRun1.end_time}));
  EXPECT_EQ(f.Read<std::int32_t>("runs/ranks", H5T_NATIVE_INT32), (std::vector<std::int32_t>{3, 1}));
  EXPECT_EQ(f.Read<std::int32_t>("runs/exit_code", H5T_NATIVE_INT32), (std::vector<std::int32_t>{4, -1}));
  EXPECT_EQ(Bits(f.Read<double>("runs/setup_s", H5T_NATIVE_DOUBLE)),
            Bits(std::vector<double>{kRun0.setup_s, kRun1.setup_s}));
  EXPECT_EQ(Bits(f.Read<double>("runs/finalise_s", H5T_NATIVE_DOUBLE)),
            Bits(std::vector<double>{kRun0.finalise_s, kRun1.finalise_s}));
  EXPECT_EQ(Bits(f.Read<double>("runs/scheduler_busy_s", H5T_NATIVE_DOUBLE)),
            Bits(std::vector<double>{kRun0.scheduler_busy_s, kRun1.scheduler_busy_s}));
}

TEST_F(ArchiveRoundTrip, Aggregates) {
  const Archive a = Archive::OpenReadOnly(path_);
  const std::vector<Aggregate> want = TestAggregates();
  const std::vector<Aggregate> got = a.ReadAggregates();
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t g = 0; g < want.size(); ++g) {
    EXPECT_EQ(Bits(got[g].delta_z_mean), Bits(want[g].delta_z_mean)) << g;
    EXPECT_EQ(Bits(got[g].delta_z_sd), Bits(want[g].delta_z_sd)) << g;
    EXPECT_EQ(Bits(got[g].delta_z_sem), Bits(want[g].delta_z_sem)) << g;
    EXPECT_EQ(got[g].delta_z_n, want[g].delta_z_n) << g;
    EXPECT_EQ(Bits(got[g].I_mean), Bits(want[g].I_mean)) << g;
    EXPECT_EQ(Bits(got[g].I_sd), Bits(want[g].I_sd)) << g;
    EXPECT_EQ(Bits(got[g].I_sem), Bits(want[g].I_sem)) << g;
    EXPECT_EQ(got[g].I_n, want[g].I_n) << g;
    EXPECT_EQ(got[g].done, want[g].done) << g;
    EXPECT_EQ(got[g].failed, want[g].failed) << g;
  }
}

// Every dataset in the file (found by walking it, not from the schema table)
// carries non-empty 'units' and 'description' string attributes.
struct VisitState {
  std::vector<std::string> datasets;
  std::vector<std::string> problems;
};

herr_t VisitObject(hid_t root, const char* name, const H5O_info_t* info, void* data) {
  auto* state = static_cast<VisitState*>(data);
  if (info->type != H5O_TYPE_DATASET) return 0;
  state->datasets.emplace_back(name);
  const hid_t ds = H5Dopen2(root, name, H5P_DEFAULT);
  if (ds < 0) {
    state->problems.push_back(std::string(name) + ": cannot open");
    return 0;
  }
  for (const char* attr_name : {"units", "description"}) {
    if (H5Aexists(ds, attr_name) <= 0) {
      state->problems.push_back(std::string(name) + ": no '" + attr_name + "' attribute");
      continue;
    }
    const hid_t attr = H5Aopen(ds, attr_name, H5P_DEFAULT);
    const hid_t type = H5Aget_type(attr);
    std::string value;
    if (H5Tget_class(type) != H5T_STRING || H5Tis_variable_str(type) > 0) {
      state->problems.push_back(std::string(name) + ": '" + attr_name + "' is not a fixed-length string");
    } else {
      value.assign(H5Tget_size(type), '\0');
      H5Aread(attr, type, value.data());
      value.resize(std::strlen(value.c_str()));
      if (value.empty()) state->problems.push_back(std::string(name) + ": empty '" + attr_name + "'");
    }
    H5Tclose(type);
    H5Aclose(attr);
  }
  H5Dclose(ds);
  return 0;
}

TEST_F(ArchiveRoundTrip, EveryDatasetHasUnitsAndDescription) {
  RawFile f(path_);
  ASSERT_GE(f.id(), 0);
  VisitState state;
  ASSERT_GE(H5Ovisit2(f.id(), H5_INDEX_NAME, H5_ITER_INC, VisitObject, &state, H5O_INFO_BASIC), 0);
  // The schema's datasets (with snapshots) plus the two provenance texts.
  EXPECT_GE(state.datasets.size(), 85u);
  EXPECT_NE(std::find(state.datasets.begin(), state.datasets.end(), "cases/snapshot_vz"), state.datasets.end());
  EXPECT_NE(std::find(state.datasets.begin(), state.datasets.end(), "provenance/campaign_text"), state.datasets.end());
  std::string all;
  for (const auto& p : state.problems) all += "\n  " + p;
  EXPECT_TRUE(state.problems.empty()) << "datasets without self-description:" << all;
}

TEST_F(ArchiveRoundTrip, CreateRefusesAnExistingFile) {
  try {
    Archive::Create(path_, MPI_COMM_SELF, TestLayout(), TestProvenance(), TestPlans(), TestGrid());
    FAIL() << "Create overwrote an existing archive";
  } catch (const ArchiveError& e) {
    EXPECT_NE(std::string(e.what()).find(path_), std::string::npos) << e.what();
  }
  // Still the same archive.
  EXPECT_EQ(Archive::OpenReadOnly(path_).ReadStatus(), (std::vector<int>{0, 2, 3}));
}

}  // namespace
}  // namespace vibrobed::archive
