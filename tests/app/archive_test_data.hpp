// The test archive's layout, plan and contents (a CaseResult with a distinctive
// value in every field, attempts, runs, aggregates), and raw HDF5 readers that
// check what the Archive API wrote independently of it: shared by the archive tests.
#pragma once

#include <gtest/gtest.h>
#include <hdf5.h>
#include <stdlib.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "vibrobed/archive/archive.hpp"

namespace vibrobed::archive {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Layout of the test archive.
constexpr int kCases = 3;
constexpr int kGridPoints = 3;
constexpr int kAxes = 2;
constexpr int kPeriods = 6;
constexpr int kWindow = 4;
constexpr int kFlowNx = 3;
constexpr int kFlowNz = 2;
constexpr int kFrames = 2;
constexpr int kSubs = 5;
constexpr int kAttemptCapacity = 4;
constexpr int kWritten = 1;  // the case with a full result
constexpr int kRunning = 2;  // only WriteRunning + WriteStatus(failed)
// Case 0 is never written past its plan.

inline std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }
inline std::vector<std::uint64_t> Bits(const std::vector<double>& v) {
  std::vector<std::uint64_t> out;
  for (double x : v) out.push_back(Bits(x));
  return out;
}

// A distinctive double: not exactly representable in short decimal, different per (a, b).
inline double Val(int a, int b) { return (a + 1) * 1000.0 + b / 7.0 + 1.0 / 3.0; }

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "vibrobed_archive_test.XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

inline Layout TestLayout() {
  Layout l;
  l.cases = kCases;
  l.grid_points = kGridPoints;
  l.replicas = 1;
  l.axis_keys = {"drive.gamma", "tube.dc"};
  l.max_periods = kPeriods;
  l.max_window = kWindow;
  l.flow_nx = kFlowNx;
  l.flow_nz = kFlowNz;
  l.snapshot_frames = kFrames;
  l.sub_particles = kSubs;
  l.attempt_capacity = kAttemptCapacity;
  return l;
}

inline Provenance TestProvenance() {
  Provenance p;
  p.campaign_name = "roundtrip";
  p.campaign_text = "[campaign]\nname = \"roundtrip\"\nscene = \"x.toml\"\n# \xc3\xa9 utf-8\n";
  p.scene_text = "[scene]\nname = \"s\"\n[drive]\ngamma = 5.0\n";
  p.git_commit = "0123456789abcdef0123456789abcdef01234567";
  p.git_dirty = true;
  p.compiler = "test-cc 1.0";
  p.mpi_version = "test-mpi";
  p.hdf5_version = "test-hdf5";
  p.campaign_seed = 18446744073709551557ull;  // above 2^63
  return p;
}

inline std::vector<CasePlan> TestPlans() {
  std::vector<CasePlan> plans;
  for (int c = 0; c < kCases; ++c) {
    CasePlan p;
    p.grid_index = c;
    p.replica = 0;
    p.seed = 0x8000000000000000ull + 977ull * static_cast<std::uint64_t>(c);
    p.params = {5.0 + c, 30.0 - 6.0 * c};
    p.gamma = 5.0 + c + 1e-12;
    p.omega = 3.0 + 1.0 / (c + 3.0);
    p.dc = c == 2 ? kNaN : 30.0 - 6.0 * c;
    plans.push_back(p);
  }
  return plans;
}

inline std::vector<std::vector<double>> TestGrid() { return {{5.0, 30.0}, {6.0, 24.0}, {7.0, 18.0}}; }

// A result with a distinctive value in every field the archive stores. The
// series are shorter than the layout's columns so the tails stay NaN.
inline CaseResult TestResult() {
  CaseResult r;
  r.status = CaseStatus::kDone;
  r.reason = "";
  r.fail_step = 424242;
  r.steps = 123456789012LL;
  r.settle_steps = 98765;
  r.dt = 2.0943951023931953e-3;
  r.wall_s = 12.5 + 1.0 / 3.0;
  r.timed_wall_s = 9.25 + 1.0 / 7.0;
  r.sub_particle_steps_per_s = 3.25e7 + 1.0 / 9.0;
  r.seed = 77;
  r.state_hash = 0xFEDCBA9876543210ull;
  r.final_kinetic_energy = 4.0 / 3.0e3;
  for (int k = 0; k < kPeriods - 1; ++k) {  // 5 of 6 strobes
    r.strobe_time.push_back(Val(1, k));
    r.z_inside.push_back(Val(2, k));
    r.z_outside.push_back(k == 0 ? -0.0 : Val(3, k));
    r.delta_z.push_back(k == 1 ? std::numeric_limits<double>::denorm_min() : Val(4, k));
  }
  r.initial_delta_z = -1.0 / 3.0;
  r.delta_z_mean = 2.0 / 3.0;
  r.delta_z_sem = 1.0 / 11.0;
  r.delta_z_samples = 4;
  r.z_outside_mean = 50.0 + 1.0 / 13.0;
  r.window_periods = 3;
  r.I = 321.0 + 1.0 / 17.0;
  r.I_per_period = r.I / 3.0;
  for (int k = 0; k < kWindow - 1; ++k) {  // 3 of 4 window periods
    r.I_period.push_back(Val(5, k));
    r.gross_period.push_back(Val(6, k));
  }
  r.flow_nx = kFlowNx;
  r.flow_nz = kFlowNz;
  r.flow_cell = 15.0;
  for (int k = 0; k < kFlowNx * kFlowNz; ++k) {
    r.flow_jx.push_back(Val(7, k));
    r.flow_jz.push_back(-Val(8, k));
    r.displacement_x.push_back(Val(9, k));
    r.displacement_z.push_back(-Val(10, k));
  }
  for (int k = 0; k < kPairClassCount; ++k) r.monitors.max_overlap[static_cast<std::size_t>(k)] = Val(11, k) * 1e-6;
  r.monitors.max_spring_strain = 0.5 + 1.0 / 19.0;
  r.monitors.containment_activations = 9876543210L;
  r.monitors.max_grains_outside = 7;
  r.monitors.max_tunnelling = 11;
  r.monitors.mean_tunnelling = 0.125 + 1.0 / 23.0;
  r.monitors.max_below_bottom = 13;
  r.monitors.max_folded_grains = 17;
  r.monitors.energy_residual = 1e-9 / 3.0;
  r.monitors.neighbour_builds = 4321;
  for (int k = 0; k < static_cast<int>(Phase::kCount); ++k) r.profile.seconds[static_cast<std::size_t>(k)] = Val(12, k);
  for (int f = 0; f < kFrames; ++f) {
    Snapshot s;
    s.time = Val(13, f);
    s.vessel_z = -Val(14, f);
    // The second frame has one sub-particle fewer: its last column stays NaN.
    const int n = f == 0 ? kSubs : kSubs - 1;
    for (int p = 0; p < n; ++p) {
      s.x.push_back(Val(15 + f, p));
      s.z.push_back(Val(17 + f, p));
      s.vx.push_back(-Val(19 + f, p));
      s.vz.push_back(-Val(21 + f, p));
    }
    r.snapshots.push_back(s);
  }
  return r;
}

inline const AttemptRecord kAttemptDone{
    kWritten,      0,    static_cast<int>(CaseStatus::kDone), "", 0, "host-a", 1.7e9 + 0.25,
    1.7e9 + 12.75, 12.5, 1.0 / 1024.0 + 1.0 / 3.0e6};
inline const AttemptRecord kAttemptFailed{
    kRunning, 1, static_cast<int>(CaseStatus::kRunning), "", 0, "host-b", 1.7e9 + 20.5, kNaN, kNaN, 2.5e-5 / 3.0};
inline const char* const kFailReason = "time step too large: dt 0.05 above the stability limit 0.0167 (run.dt)";
inline const RunRecord kRun0{"sweep",
                      "vibrobed sweep roundtrip.toml --grace 5",
                      1.7e9,
                      1.7e9 + 30.0,
                      3,
                      "0123456789abcdef0123456789abcdef01234567",
                      4,
                      0.5 + 1.0 / 3.0,
                      0.25 + 1.0 / 7.0,
                      1.0 / 11.0};
inline const RunRecord kRun1{"rerun", "vibrobed rerun roundtrip.h5 --case 2", 1.8e9, kNaN, 1, "deadbeef", -1, 1e-3 / 3.0, kNaN,
                      0.0};

inline std::vector<Aggregate> TestAggregates() {
  return {{1.0 / 3.0, 0.25, 0.125, 2, 100.0 / 3.0, 5.5, 2.75, 2, 2, 1},
          {kNaN, kNaN, kNaN, 0, 7.0, kNaN, kNaN, 1, 1, 0},
          {-2.0 / 3.0, 1e-300, 5e-301, 9, -0.0, 1e300, 5e299, 8, 9, 3}};
}

// Raw readers (HDF5 C API) for what the Archive API reads only as doubles or not at all.
class RawFile {
 public:
  explicit RawFile(const std::string& path) : id_(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {}
  ~RawFile() {
    if (id_ >= 0) H5Fclose(id_);
  }
  hid_t id() const { return id_; }

  template <typename T>
  std::vector<T> Read(const char* name, hid_t mem_type) const {
    const hid_t ds = H5Dopen2(id_, name, H5P_DEFAULT);
    EXPECT_GE(ds, 0) << name;
    if (ds < 0) return {};
    const hid_t space = H5Dget_space(ds);
    std::vector<T> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
    EXPECT_GE(H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << name;
    H5Sclose(space);
    H5Dclose(ds);
    return v;
  }

  std::vector<std::string> Strings(const char* name) const {
    const hid_t ds = H5Dopen2(id_, name, H5P_DEFAULT);
    EXPECT_GE(ds, 0) << name;
    if (ds < 0) return {};
    const hid_t type = H5Dget_type(ds);
    const std::size_t size = H5Tget_size(type);
    const hid_t space = H5Dget_space(ds);
    const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space));
    std::vector<char> raw(n * size);
    EXPECT_GE(H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()), 0) << name;
    std::vector<std::string> out;
    for (std::size_t k = 0; k < n; ++k) out.emplace_back(raw.data() + k * size, strnlen(raw.data() + k * size, size));
    H5Sclose(space);
    H5Tclose(type);
    H5Dclose(ds);
    return out;
  }

  std::vector<hsize_t> Dims(const char* name) const {
    const hid_t ds = H5Dopen2(id_, name, H5P_DEFAULT);
    EXPECT_GE(ds, 0) << name;
    if (ds < 0) return {};
    const hid_t space = H5Dget_space(ds);
    std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    H5Sclose(space);
    H5Dclose(ds);
    return dims;
  }

  std::int64_t IntAttribute(const char* object, const char* name) const {
    std::int64_t v = -12345;
    const hid_t attr = H5Aopen_by_name(id_, object, name, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(attr, 0) << object << " " << name;
    if (attr < 0) return v;
    EXPECT_GE(H5Aread(attr, H5T_NATIVE_INT64, &v), 0);
    H5Aclose(attr);
    return v;
  }

  std::string StringAttribute(const char* object, const char* name) const {
    const hid_t attr = H5Aopen_by_name(id_, object, name, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(attr, 0) << object << " " << name;
    if (attr < 0) return "<missing>";
    const hid_t type = H5Aget_type(attr);
    std::string v(H5Tget_size(type), '\0');
    EXPECT_GE(H5Aread(attr, type, v.data()), 0);
    v.resize(std::strlen(v.c_str()));
    H5Tclose(type);
    H5Aclose(attr);
    return v;
  }

 private:
  hid_t id_;
};

// Row `row` of a [cases, ...] dataset read flat, `per_row` values a row.
inline std::vector<double> Row(const std::vector<double>& flat, int row, std::size_t per_row) {
  return {flat.begin() + static_cast<std::ptrdiff_t>(row * per_row),
          flat.begin() + static_cast<std::ptrdiff_t>((row + 1) * per_row)};
}

// The expected row of a series column: the values, then NaN up to `width`.
inline std::vector<double> Padded(std::vector<double> v, std::size_t width) {
  v.resize(width, kNaN);
  return v;
}

inline std::vector<double> AllNaN(std::size_t n) { return std::vector<double>(n, kNaN); }

}  // namespace vibrobed::archive
