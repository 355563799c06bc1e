// Foreign, missing and newer files are refused with a clear ArchiveError, and
// the aggregates over replicas have their analytic values.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "archive_test_data.hpp"
#include "vibrobed/archive/archive.hpp"

namespace vibrobed::archive {
namespace {

// The message of the ArchiveError OpenReadOnly throws for `path` (empty if none).
std::string OpenError(const std::string& path) {
  try {
    Archive::OpenReadOnly(path);
  } catch (const ArchiveError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not an ArchiveError: ") + e.what();
  }
  return "";
}

TEST(ArchiveOpen, RefusesANonHdf5File) {
  TempDir dir;
  const std::string path = dir.File("notes.h5");
  std::ofstream(path) << "this is a text file, not an archive\n";
  const std::string error = OpenError(path);
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("not HDF5"), std::string::npos) << error;
}

TEST(ArchiveOpen, RefusesAMissingFile) {
  TempDir dir;
  const std::string path = dir.File("missing.h5");
  const std::string error = OpenError(path);
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(path)) << "opening read-only created the file";
}

TEST(ArchiveOpen, RefusesAForeignHdf5File) {
  TempDir dir;
  const std::string path = dir.File("foreign.h5");
  {
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hsize_t dims[1] = {4};
    const hid_t space = H5Screate_simple(1, dims, nullptr);
    const hid_t ds = H5Dcreate2(f, "data", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const double v[4] = {1, 2, 3, 4};
    H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
    H5Dclose(ds);
    H5Sclose(space);
    H5Fclose(f);
  }
  const std::string error = OpenError(path);
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("not a vibrobed archive"), std::string::npos) << error;
}

TEST(ArchiveOpen, RefusesANewerSchema) {
  TempDir dir;
  const std::string path = dir.File("newer.h5");
  Archive::Create(path, MPI_COMM_SELF, TestLayout(), TestProvenance(), TestPlans(), TestGrid()).Close();
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t attr = H5Aopen(f, "schema_version", H5P_DEFAULT);
    const std::int64_t v = 99;
    ASSERT_GE(H5Awrite(attr, H5T_NATIVE_INT64, &v), 0);
    H5Aclose(attr);
    H5Fclose(f);
  }
  const std::string error = OpenError(path);
  EXPECT_NE(error.find("99"), std::string::npos) << error;
  EXPECT_NE(error.find("newer"), std::string::npos) << error;
}

TEST(ComputeAggregates, AnalyticMeanSdSemAndCounts) {
  CaseSummary s;
  auto add = [&](std::int64_t g, CaseStatus st, double dz, double flux) {
    s.status.push_back(static_cast<int>(st));
    s.grid_index.push_back(g);
    s.replica.push_back(static_cast<int>(s.replica.size()));
    s.delta_z_mean.push_back(dz);
    s.I.push_back(flux);
    s.reason.emplace_back();
    s.params.push_back({});
  };
  // Grid point 0: three done replicas, one failed and one pending whose values must be ignored.
  add(0, CaseStatus::kDone, 1.0, 10.0);
  add(0, CaseStatus::kDone, 2.0, 20.0);
  add(0, CaseStatus::kDone, 3.0, 60.0);
  add(0, CaseStatus::kFailed, 100.0, 1000.0);
  add(0, CaseStatus::kPending, 200.0, 2000.0);
  // Grid point 1: one done replica without a finite delta z, one running.
  add(1, CaseStatus::kDone, kNaN, 5.0);
  add(1, CaseStatus::kRunning, 7.0, 7.0);
  // Grid point 2: two failed.
  add(2, CaseStatus::kFailed, 1.0, 1.0);
  add(2, CaseStatus::kFailed, 1.0, 1.0);
  // Grid point 3: nothing. A case with a grid index past the end is ignored.
  add(9, CaseStatus::kDone, 1.0, 1.0);

  const std::vector<Aggregate> agg = ComputeAggregates(s, 4);
  ASSERT_EQ(agg.size(), 4u);
  // dz {1, 2, 3}: mean 2, sd 1, sem 1/sqrt(3).  I {10, 20, 60}: mean 30, sd sqrt(700), sem sqrt(700/3).
  EXPECT_DOUBLE_EQ(agg[0].delta_z_mean, 2.0);
  EXPECT_DOUBLE_EQ(agg[0].delta_z_sd, 1.0);
  EXPECT_DOUBLE_EQ(agg[0].delta_z_sem, 1.0 / std::sqrt(3.0));
  EXPECT_EQ(agg[0].delta_z_n, 3);
  EXPECT_DOUBLE_EQ(agg[0].I_mean, 30.0);
  EXPECT_DOUBLE_EQ(agg[0].I_sd, std::sqrt(700.0));
  EXPECT_DOUBLE_EQ(agg[0].I_sem, std::sqrt(700.0 / 3.0));
  EXPECT_EQ(agg[0].I_n, 3);
  EXPECT_EQ(agg[0].done, 3);
  EXPECT_EQ(agg[0].failed, 1);

  EXPECT_TRUE(std::isnan(agg[1].delta_z_mean));
  EXPECT_TRUE(std::isnan(agg[1].delta_z_sd));
  EXPECT_TRUE(std::isnan(agg[1].delta_z_sem));
  EXPECT_EQ(agg[1].delta_z_n, 0);
  EXPECT_DOUBLE_EQ(agg[1].I_mean, 5.0);
  EXPECT_TRUE(std::isnan(agg[1].I_sd));  // one sample: no spread
  EXPECT_TRUE(std::isnan(agg[1].I_sem));
  EXPECT_EQ(agg[1].I_n, 1);
  EXPECT_EQ(agg[1].done, 1);
  EXPECT_EQ(agg[1].failed, 0);

  EXPECT_TRUE(std::isnan(agg[2].delta_z_mean));
  EXPECT_TRUE(std::isnan(agg[2].I_mean));
  EXPECT_EQ(agg[2].delta_z_n, 0);
  EXPECT_EQ(agg[2].I_n, 0);
  EXPECT_EQ(agg[2].done, 0);
  EXPECT_EQ(agg[2].failed, 2);

  EXPECT_TRUE(std::isnan(agg[3].delta_z_mean));
  EXPECT_EQ(agg[3].done, 0);
  EXPECT_EQ(agg[3].failed, 0);
}

}  // namespace
}  // namespace vibrobed::archive
