// vibrobed run SCENE: one case from the command line.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <boost/mpi/communicator.hpp>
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
#include "vibrobed/campaign/runner.hpp"
#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/scene/campaign_file.hpp"
#include "vibrobed/scene/scene_file.hpp"

namespace vibrobed::app {
namespace fs = std::filesystem;

namespace {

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

void PrintSummary(const RunOptions& o, const SceneDef& scene, const CaseResult& r) {
  if (o.json) {
    std::vector<std::string> echoed = o.overrides;
    if (o.seed) echoed.push_back("run.seed=" + std::to_string(*o.seed));
    std::printf("%s\n", CaseSummaryJson(scene, r, echoed).c_str());
    return;
  }
  std::printf("%s: %s%s%s after %ld steps in %.2f s (%.3g sub-particle steps/s)\n", scene.name.c_str(),
              StatusName(r.status), r.reason.empty() ? "" : ": ", r.reason.c_str(), r.steps, r.wall_s,
              r.sub_particle_steps_per_s);
  if (std::isfinite(r.delta_z_mean)) {
    std::printf("  delta z = %.3f +- %.3f (initial %.3f)\n", r.delta_z_mean, r.delta_z_sem, r.initial_delta_z);
  }
  if (std::isfinite(r.I))
    std::printf("  I = %.0f over %d periods (%.1f per period)\n", r.I, r.window_periods, r.I_per_period);
}

// run --out: the case as the sweep of a one-case campaign (its scene, the --set
// overrides and the seed), so that its archive is made, checked and written as
// every campaign's is. The sweep's pre-flight refusals come before MPI starts,
// and all of them before the case runs.
int RunIntoArchive(const RunOptions& o, const SceneDef& scene, const std::string& scene_text) {
  const std::string& path = *o.out;
  scene::CampaignDef def;
  try {
    def = scene::ParseCampaign(SynthesizedCampaign(o, scene, scene_text), path + ":/provenance/campaign_text",
                               scene_text);
  } catch (const scene::InputError& e) {
    spdlog::error("--out: the case cannot be stored as a campaign: {}", Shown(e.what()));
    return campaign::kExitBadInput;
  }
  if (const std::string refusal = campaign::PreflightSweep(def, path); !refusal.empty()) {
    spdlog::error("{}", Shown(refusal));
    return campaign::kExitBadInput;
  }
  boost::mpi::environment env(boost::mpi::threading::single, false);
  const boost::mpi::communicator self(MPI_COMM_SELF, boost::mpi::comm_attach);
  campaign::RunnerOptions options;
  options.command_line = o.command_line;
  options.failed_exit_code = campaign::kExitCaseFailed;
  // run has no --grace: Ctrl-C stops its one case at once, and resume runs it again.
  options.grace_s = 0.0;
  archive::Layout layout;
  std::optional<CaseResult> result;
  options.case_committed = [&](const archive::Layout& l, const CaseResult& r) {
    layout = l;
    result = r;
  };
  int code = campaign::kExitInternal;
  try {
    code = campaign::Sweep(self, def, path, options, "run");
    if (result && !result->snapshots.empty()) archive::WriteXdmf(path, layout, *result);
  } catch (const std::exception& e) {
    spdlog::error("writing '{}' failed: {}", Shown(path), Shown(e.what()));
    // HDF5 keeps a file whose closing flush failed (e.g. the disk filled up) and
    // crashes closing it again in MPI_Finalize: leave without finalising.
    std::fflush(nullptr);
    std::_Exit(campaign::kExitInternal);
  }
  // A case stopped by a signal is pending in the archive, to be resumed: no summary of it.
  if (result && (result->status == CaseStatus::kDone || result->status == CaseStatus::kFailed)) {
    PrintSummary(o, scene, *result);
  }
  return code;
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
  if (o.out) return RunIntoArchive(o, scene, scene_text);
  ProgressLine progress;
  CaseHooks hooks;
  hooks.progress = [&](std::string_view stage, double f) { progress.Update(stage, f); };
  const CaseResult r = RunCase(scene, hooks);
  progress.End();
  PrintSummary(o, scene, r);
  return r.status == CaseStatus::kDone ? campaign::kExitDone : campaign::kExitCaseFailed;
}

}  // namespace vibrobed::app
