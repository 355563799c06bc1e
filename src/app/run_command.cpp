// vibrobed run SCENE: one case from the command line.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <toml++/toml.h>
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
#include "vibrobed/campaign/output_path.hpp"
#include "vibrobed/campaign/runner.hpp"
#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/core/measure/flow_tracker.hpp"
#include "vibrobed/scene/campaign_file.hpp"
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

// `s` as a TOML basic string: quotes, backslashes and control characters escaped.
std::string TomlString(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          out += fmt::format("\\u{:04X}", c);
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

// The stored campaign of `run --out`: the scene, the overrides and the seed, so
// that resume and rerun rebuild exactly this case. Each --set value is written
// as the TOML value it parses as, or else as a quoted string (the bare words
// --set accepts); the seed the case ran with is campaign.case_seed, the seed of
// a one-case campaign as given (docs/CAMPAIGNS.md). The text is parsed back
// before the case runs; a value the campaign refuses as a literal is retried as
// a string.
std::string CampaignText(const RunOptions& o, const SceneDef& scene, const std::vector<bool>& as_string) {
  std::string text = fmt::format(
      "# written by 'vibrobed run': a campaign of one case\n[campaign]\nname = {}\nscene = {}\n"
      "replicas = 1\nseed = {}\ncase_seed = {}\n",
      TomlString(scene.name), TomlString(fs::absolute(o.scene_file).string()), scene.run.seed, scene.run.seed);
  bool set_header = false;
  for (std::size_t k = 0; k < o.overrides.size(); ++k) {
    const std::string& kv = o.overrides[k];
    const auto eq = kv.find('=');
    const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
    std::string trimmed = key;
    std::erase(trimmed, ' ');
    if (trimmed == "run.seed") continue;  // campaign.case_seed above, the value the case ran with
    bool later = false;  // --set applies in order: the last of a key wins, and TOML allows a key once
    for (std::size_t j = k + 1; j < o.overrides.size(); ++j) later |= o.overrides[j].substr(0, o.overrides[j].find('=')) == key;
    if (later) continue;
    if (!set_header) text += "[set]\n";
    set_header = true;
    text += fmt::format("{} = {}\n", TomlString(key), as_string[k] ? TomlString(value) : value);
  }
  return text;
}

bool CampaignParses(const std::string& text, const std::string& scene_text) {
  try {
    (void)scene::ParseCampaign(text, "run --out campaign", scene_text);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// A --set value that is a TOML value as written ("5", "true", "[1, 2]", "\"x\"").
bool IsTomlValue(const std::string& value) {
  if (value.find_first_of("\n\r") != std::string::npos) return false;
  try {
    const toml::table t = toml::parse("v = " + value);
    return t.size() == 1 && t.contains("v");
  } catch (const std::exception&) {
    return false;
  }
}

std::string SynthesizedCampaign(const RunOptions& o, const SceneDef& scene, const std::string& scene_text) {
  std::vector<bool> as_string(o.overrides.size(), false);
  for (std::size_t k = 0; k < o.overrides.size(); ++k) {
    const std::string& kv = o.overrides[k];
    as_string[k] = !IsTomlValue(kv.substr(kv.find('=') + 1));
  }
  std::string text = CampaignText(o, scene, as_string);
  // A literal the scene takes as text (scene.name=2024: --set stores the string "2024").
  for (std::size_t k = 0; k < o.overrides.size() && !CampaignParses(text, scene_text); ++k) {
    if (as_string[k]) continue;
    as_string[k] = true;
    std::string retry = CampaignText(o, scene, as_string);
    if (CampaignParses(retry, scene_text)) return retry;
    as_string[k] = false;
  }
  return text;
}

void WriteCaseArchive(const RunOptions& o, const SceneDef& scene, const std::string& scene_text,
                      const std::string& campaign_text, const CaseResult& r, double start, double end) {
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
  archive::Provenance prov{scene.name,        campaign_text,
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
  std::string campaign_text;
  if (o.out) {
    // Every check of the output before the case runs: a case is never computed to be thrown away.
    if (const std::string problem = campaign::CheckOutputPath(*o.out); !problem.empty()) {
      spdlog::error("{}", Shown(problem));
      return campaign::kExitBadInput;
    }
    std::error_code ec;
    const fs::path out(*o.out);
    if (fs::symlink_status(*o.out + ".partial", ec).type() != fs::file_type::not_found) {
      spdlog::error("'{}.partial' exists (left by an interrupted 'vibrobed run --out'?): remove it first",
                    Shown(*o.out));
      return campaign::kExitBadInput;
    }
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
  if (o.out) {
    campaign_text = SynthesizedCampaign(o, scene, scene_text);
    try {
      (void)scene::ParseCampaign(campaign_text, *o.out + ":/provenance/campaign_text", scene_text);
    } catch (const scene::InputError& e) {
      spdlog::error("--out: the case cannot be stored as a campaign: {}", Shown(e.what()));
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
      WriteCaseArchive(o, scene, scene_text, campaign_text, r, start, end);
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
