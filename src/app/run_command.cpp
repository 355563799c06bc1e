// vibrobed run SCENE: one case from the command line.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <boost/mpi/environment.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "commands.hpp"
#include "json_summary.hpp"
#include "shown.hpp"
#include "vibrobed/archive/archive.hpp"
#include "vibrobed/archive/xdmf.hpp"
#include "vibrobed/campaign/build_info.hpp"
#include "vibrobed/campaign/runner.hpp"
#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/core/measure/flow_tracker.hpp"
#include "vibrobed/scene/scene_file.hpp"

namespace vibrobed::app {
namespace fs = std::filesystem;

namespace {

constexpr int kExitCaseFailed = 3;

class ProgressLine {
 public:
  ProgressLine() : tty_(isatty(STDERR_FILENO) != 0) {}
  void Update(std::string_view stage, double fraction) {
    if (!spdlog::should_log(spdlog::level::info)) return;  // -q
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(tty_ ? 200 : 5000) && fraction < 1.0) return;
    last_ = now;
    std::fprintf(stderr, "%svibrobed: %-6.*s %5.1f%%%s", tty_ ? "\r" : "", static_cast<int>(stage.size()), stage.data(),
                 100.0 * fraction, tty_ ? "" : "\n");
    std::fflush(stderr);
    shown_ = true;
  }
  void End() {
    if (shown_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool tty_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point last_{};
};

std::string SynthesizedCampaign(const RunOptions& o, const SceneDef& scene) {
  std::string text = fmt::format(
      "# written by 'vibrobed run': a campaign of one case\n[campaign]\nname = \"{}\"\nscene = \"{}\"\n"
      "replicas = 1\nseed = {}\n",
      scene.name, fs::absolute(o.scene_file).string(), scene.run.seed);
  // run.seed is the campaign's seed above: a campaign may not set it in [set].
  bool set_header = false;
  for (const auto& kv : o.overrides) {
    const auto eq = kv.find('=');
    const std::string key = kv.substr(0, eq);
    std::string trimmed = key;
    std::erase(trimmed, ' ');
    if (trimmed == "run.seed") continue;
    if (!set_header) text += "[set]\n";
    set_header = true;
    text += fmt::format("\"{}\" = {}\n", key, kv.substr(eq + 1));
  }
  return text;
}

void WriteCaseArchive(const RunOptions& o, const SceneDef& scene, const std::string& scene_text, const CaseResult& r,
                      double start, double end) {
  archive::Layout layout;
  layout.cases = 1;
  layout.grid_points = 1;
  layout.max_periods = std::max<int>(1, static_cast<int>(std::lround(scene.run.periods)));
  layout.max_window = std::max(1, layout.max_periods - scene.run.transient_periods);
  const FlowTracker flow(scene);
  layout.flow_nx = flow.nx();
  layout.flow_nz = flow.nz();
  layout.snapshot_frames = static_cast<int>(r.snapshots.size());
  layout.sub_particles = r.snapshots.empty() ? 0 : static_cast<std::int64_t>(r.snapshots.front().x.size());
  layout.attempt_capacity = 4;
  const campaign::BuildInfo build = campaign::CurrentBuildInfo(true);
  archive::Provenance prov{scene.name,        SynthesizedCampaign(o, scene),
                           scene_text,        build.git_commit,
                           build.git_dirty,   build.compiler,
                           build.mpi_version, build.hdf5_version,
                           scene.run.seed};
  archive::CasePlan plan;
  plan.seed = scene.run.seed;
  plan.gamma = scene.drive.gamma;
  plan.omega = scene.drive.omega;
  plan.dc = scene.tube.enabled ? scene.tube.dc : std::nan("");
  const std::string path = *o.out;
  const std::string partial = path + ".partial";
  {
    archive::Archive a = archive::Archive::Create(partial, MPI_COMM_SELF, layout, prov, {plan}, {{}});
    const std::string host = campaign::HostName();
    const std::int64_t run_row = a.ReserveRows(1);
    a.WriteRun(run_row, {"run", o.command_line, start, end, 1, build.git_commit,
                         r.status == CaseStatus::kDone ? 0 : kExitCaseFailed});
    a.WriteResult(0, r, 0, host, start, end);
    a.WriteAttempt(
        0, {0, static_cast<int>(run_row), static_cast<int>(r.status), r.reason, 0, host, start, end, end - start});
    a.WriteStatus(0, r.status, r.reason);
    const std::vector<archive::Aggregate> agg = archive::ComputeAggregates(a.ReadSummary(), 1);
    a.WriteAggregates(agg);
    a.Flush();
    a.Close();
  }
  fs::rename(partial, path);
  if (!r.snapshots.empty()) archive::WriteXdmf(path, layout, r);
}

// About how many bytes the archive of one case takes (as the sweep estimates a campaign's).
std::uintmax_t EstimatedCaseArchiveBytes(const SceneDef& scene) {
  const auto periods = static_cast<std::uintmax_t>(std::max<long>(1, std::lround(scene.run.periods)));
  const FlowTracker flow(scene);
  const std::uintmax_t cells = static_cast<std::uintmax_t>(flow.nx()) * static_cast<std::uintmax_t>(flow.nz());
  std::uintmax_t frames = 0;
  if (scene.measure.snapshot_every > 0) {
    frames = (periods / static_cast<std::uintmax_t>(scene.measure.snapshot_every) + 1) *
             std::max<std::size_t>(1, scene.measure.snapshot_phases.size());
  }
  const std::uintmax_t subs =
      static_cast<std::uintmax_t>(scene.grains.count) * (scene.grains.shape == GrainShape::kPoeschel ? 5 : 1);
  const std::uintmax_t bytes = 8 * (80 + 6 * periods + 4 * cells + 2 * frames + 4 * frames * subs) +
                               archive::kReasonLength + archive::kHostLength;
  return (bytes + (1u << 20)) * 11 / 10;
}

}  // namespace

int RunOneCase(const RunOptions& o) {
  SceneDef scene;
  std::string scene_text;
  try {
    std::vector<std::string> overrides = o.overrides;
    if (o.seed) overrides.push_back("run.seed=" + std::to_string(*o.seed));
    scene::SceneDocument doc = scene::SceneDocument::FromFile(o.scene_file);
    for (const auto& kv : overrides) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos) {
        throw scene::InputError(o.scene_file, 0, kv, "--set needs section.key=value");
      }
      doc.Set(kv.substr(0, eq), kv.substr(eq + 1), "--set");
    }
    scene = doc.Build();
    scene_text = doc.text();
  } catch (const scene::InputError& e) {
    spdlog::error("{}", e.what());
    return campaign::kExitBadInput;
  }
  if (o.out) {
    std::error_code ec;
    const fs::path out(*o.out);
    const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
    if (fs::exists(out, ec)) {
      spdlog::error("output '{}' already exists; remove it or choose another --out", Shown(*o.out));
      return campaign::kExitBadInput;
    }
    if (!fs::is_directory(dir, ec) || ::access(dir.c_str(), W_OK) != 0) {
      spdlog::error("output directory '{}' does not exist or is not writable", Shown(dir.string()));
      return campaign::kExitBadInput;
    }
    // Refuse a full disk before the case runs, not after.
    const std::uintmax_t needed = EstimatedCaseArchiveBytes(scene);
    struct statvfs vfs {};
    if (::statvfs(dir.c_str(), &vfs) == 0 && static_cast<std::uintmax_t>(vfs.f_bavail) * vfs.f_frsize < needed) {
      std::fprintf(stderr, "vibrobed: not enough free space in '%s': the archive needs about %ju MiB, %ju MiB free\n",
                   Shown(dir.string()).c_str(), needed >> 20,
                   (static_cast<std::uintmax_t>(vfs.f_bavail) * vfs.f_frsize) >> 20);
      return campaign::kExitBadInput;
    }
  }
  ProgressLine progress;
  CaseHooks hooks;
  hooks.progress = [&](std::string_view stage, double f) { progress.Update(stage, f); };
  const double start = campaign::UnixTime();
  const CaseResult r = RunCase(scene, hooks);
  const double end = campaign::UnixTime();
  progress.End();
  if (o.out) {
    boost::mpi::environment env(boost::mpi::threading::single, false);
    try {
      WriteCaseArchive(o, scene, scene_text, r, start, end);
    } catch (const std::exception& e) {
      spdlog::error("writing '{}' failed: {}", Shown(*o.out), Shown(e.what()));
      std::error_code ec;
      fs::remove(*o.out + ".partial", ec);
      // HDF5 keeps a file whose closing flush failed (e.g. the disk filled up) and
      // crashes closing it again in MPI_Finalize: leave without finalising.
      std::fflush(nullptr);
      std::_Exit(campaign::kExitInternal);
    }
  }
  if (o.json) {
    std::vector<std::string> echoed = o.overrides;
    if (o.seed) echoed.push_back("run.seed=" + std::to_string(*o.seed));
    std::printf("%s\n", CaseSummaryJson(scene, r, echoed).c_str());
  } else {
    std::printf("%s: %s%s%s after %ld steps in %.2f s (%.3g sub-particle steps/s)\n", scene.name.c_str(),
                StatusName(r.status), r.reason.empty() ? "" : ": ", r.reason.c_str(), r.steps, r.wall_s,
                r.sub_particle_steps_per_s);
    if (std::isfinite(r.delta_z_mean)) {
      std::printf("  delta z = %.3f +- %.3f (initial %.3f)\n", r.delta_z_mean, r.delta_z_sem, r.initial_delta_z);
    }
    if (std::isfinite(r.I))
      std::printf("  I = %.0f over %d periods (%.1f per period)\n", r.I, r.window_periods, r.I_per_period);
  }
  return r.status == CaseStatus::kDone ? campaign::kExitDone : kExitCaseFailed;
}

}  // namespace vibrobed::app
