// vibrobed: vibrated-bed DEM campaigns. Subcommands: run, sweep, resume, rerun, extend, status, verify.
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <boost/mpi/communicator.hpp>
#include <boost/mpi/environment.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <stdexcept>

#include "commands.hpp"
#include "shown.hpp"
#include "vibrobed/campaign/build_info.hpp"
#include "vibrobed/campaign/runner.hpp"
#include "vibrobed/core/lanes.hpp"
#include "vibrobed/scene/input_limits.hpp"

namespace {

using vibrobed::app::Shown;

// run.seed's range, [0, 2^63 - 1]: a larger or negative --seed is refused, not
// clamped (CLI11 would convert it with saturation).
std::string CheckSeed(const std::string& text) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end ||
      value > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    return "must be an integer in [0, " + std::to_string(std::numeric_limits<std::int64_t>::max()) + "], got '" +
           Shown(text, 200) + "'";
  }
  return "";
}

// Edit distance, for "did you mean".
std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The first word that is not an option must be a subcommand; "" when it is
// one (or there is none), else the one-line complaint with the closest name.
std::string UnknownSubcommand(int argc, char** argv, const CLI::App& cli) {
  for (int k = 1; k < argc; ++k) {
    const std::string word = argv[k];
    if (word.empty() || word[0] == '-') continue;
    std::string best;
    std::size_t best_distance = 3;  // suggest only names within 2 edits
    for (const CLI::App* sub : cli.get_subcommands([](const CLI::App*) { return true; })) {
      if (sub->get_name() == word) return "";
      const std::size_t d = EditDistance(word, sub->get_name());
      if (d < best_distance) best_distance = d, best = sub->get_name();
    }
    std::string text = "unknown command '" + word + "'";
    if (!best.empty()) text += ", did you mean '" + best + "'?";
    return text + " (vibrobed --help lists the commands)";
  }
  return "";
}

// Seconds in [lo, hi] (lo excluded when `positive`), finite: NaN, inf and 1e300 are refused.
CLI::Validator Seconds(double lo, double hi, bool positive) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool ok = !text.empty() && end == text.c_str() + text.size() && std::isfinite(v) &&
                        (positive ? v > lo : v >= lo) && v <= hi;
        if (ok) return "";
        char range[96];
        std::snprintf(range, sizeof range, "%s%g, %g]", positive ? "(" : "[", lo, hi);
        return "must be a finite number of seconds in " + std::string(range) + ", got '" + Shown(text, 200) + "'";
      },
      "SECONDS");
}

std::string VersionText() {
  const vibrobed::campaign::BuildInfo build = vibrobed::campaign::CurrentBuildInfo(false);
  return std::string("vibrobed ") + VIBROBED_VERSION + " (git " + build.git_commit + (build.git_dirty ? "-dirty" : "") +
         ", " + VIBROBED_BUILD_TYPE + " build, " + build.compiler + ", HDF5 " + build.hdf5_version + ")";
}

// The CLI's own messages go through spdlog on stderr as "vibrobed: ...";
// -v shows debug messages, -q only warnings and errors.
void SetUpLogging(int verbosity) {
  auto logger = spdlog::stderr_logger_st("vibrobed");
  logger->set_pattern("%n: %v");
  logger->set_level(verbosity > 0 ? spdlog::level::debug : verbosity < 0 ? spdlog::level::warn : spdlog::level::info);
  spdlog::set_default_logger(logger);
}

// An MPI launcher (mpirun/prterun, srun with PMIx or PMI-2) puts the rank in
// the environment; without one, MPI_Init makes this process an Open MPI
// singleton, which forks its own orted and starts progress threads.
bool StartedByMpiLauncher() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_FD"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

std::string JoinArgs(int argc, char** argv) {
  std::string s;
  for (int k = 0; k < argc; ++k) s += (k ? " " : "") + std::string(argv[k]);
  return s;
}

}  // namespace

namespace {

int Main(int argc, char** argv) {
  namespace app = vibrobed::app;
  namespace campaign = vibrobed::campaign;
  namespace scene = vibrobed::scene;
  CLI::App cli{"vibrobed: a vibrated bed of composite grains with a tube (Maeno 1995), in campaigns"};
  cli.require_subcommand(0, 1);
  cli.fallthrough();  // -v, -q also after the subcommand: vibrobed status FILE -q
  bool show_version = false, verbose = false, quiet = false;
  cli.add_flag("--version", show_version, "print the version, git commit and build type, and exit");
  cli.add_flag("-v,--verbose", verbose, "more messages from the command line tool (debug level)");
  cli.add_flag("-q,--quiet", quiet, "only warnings and errors from the command line tool");

  app::RunOptions run;
  std::string seed;
  auto* run_cmd = cli.add_subcommand("run", "run one case of a scene");
  run_cmd->add_option("scene", run.scene_file, "scene file (TOML)")->required();
  run_cmd->add_option("--set", run.overrides, "override a scene key: section.key=value (repeatable)");
  auto* seed_opt = run_cmd->add_option("--seed", seed, "initial-state seed in [0, 2^63 - 1] (same as --set run.seed=N)")
                       ->check(CheckSeed);
  run_cmd->add_flag("--json", run.json, "print a one-line JSON summary on stdout");
  std::string run_out;
  auto* run_out_opt = run_cmd->add_option("--out", run_out, "write the case as an archive of one case");

  std::string campaign_file, sweep_out, archive_path;
  campaign::RunnerOptions runner;
  auto add_runner_options = [&](CLI::App* cmd) {
    cmd->add_option("--grace", runner.grace_s, "seconds running cases may continue after SIGTERM/SIGUSR1")
        ->capture_default_str()
        ->check(Seconds(0.0, scene::kMaxGraceSeconds, false));
    cmd->add_option("--progress-interval", runner.progress_interval_s, "seconds between progress lines")
        ->capture_default_str()
        ->check(Seconds(0.0, scene::kMaxProgressIntervalSeconds, true));
  };
  auto* sweep_cmd = cli.add_subcommand("sweep", "run a campaign (use under mpirun; rank 0 schedules)");
  sweep_cmd->add_option("campaign", campaign_file, "campaign file (TOML)")->required();
  auto* sweep_out_opt = sweep_cmd->add_option("--out", sweep_out, "archive path (default: the campaign's output)");
  bool dry_run = false;
  sweep_cmd->add_flag("--dry-run", dry_run,
                      "print the plan (cases, grid, replicas, archive size, cost and time) and create nothing");
  add_runner_options(sweep_cmd);

  auto* resume_cmd = cli.add_subcommand("resume", "continue an interrupted campaign (its pending and running cases)");
  resume_cmd->add_option("archive", archive_path, "campaign archive")->required();
  add_runner_options(resume_cmd);

  auto* extend_cmd = cli.add_subcommand(
      "extend", "grow an archive by more replicas or new axis values (a campaign file that only adds those)");
  extend_cmd->add_option("archive", archive_path, "campaign archive")->required();
  extend_cmd->add_option("campaign", campaign_file, "the grown campaign file (TOML)")->required();
  add_runner_options(extend_cmd);

  campaign::RerunSelection selection;
  auto* rerun_cmd = cli.add_subcommand("rerun", "rerun cases into the same archive and recompute the aggregates");
  rerun_cmd->add_option("archive", archive_path, "campaign archive")->required();
  auto* failed_opt = rerun_cmd->add_flag("--failed", selection.failed, "rerun every failed case");
  auto* case_opt = rerun_cmd->add_option("--case", selection.case_ids, "rerun these case ids");
  auto* corrupt_opt = rerun_cmd->add_flag(
      "--corrupt", selection.corrupt, "rerun every committed case whose data no longer match its row checksum");
  auto* where_opt =
      rerun_cmd->add_option("--where", selection.where, "rerun cases matching, e.g. 'gamma==7 && omega==3'");
  rerun_cmd->add_option("--set", selection.set,
                        "override a scene key for the rerun cases: section.key=value (repeatable); run-control keys "
                        "(run.wall_time_limit_s, run.max_dt_fraction) freely, others need --allow-physics-change");
  rerun_cmd->add_flag("--allow-physics-change", selection.allow_physics_change,
                      "allow --set of keys that change the physics; the cases are marked modified");
  add_runner_options(rerun_cmd);

  auto* verify_cmd = cli.add_subcommand(
      "verify", "check every committed case row against its checksum (exit 0 clean, 5 mismatches; no MPI needed)");
  verify_cmd->add_option("archive", archive_path, "campaign archive")->required();

  bool status_json = false;
  auto* status_cmd = cli.add_subcommand("status", "progress, failures and aggregates of an archive (no MPI needed)");
  status_cmd->add_option("archive", archive_path, "campaign archive")->required();
  status_cmd->add_flag("--json", status_json, "machine-readable output");

  const std::string unknown = UnknownSubcommand(argc, argv, cli);
  SetUpLogging(0);
  if (!unknown.empty()) {
    spdlog::error("{}", unknown);
    return campaign::kExitBadInput;
  }
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);  // --help
    std::fprintf(stderr, "vibrobed: %s (see --help)\n", Shown(e.what()).c_str());
    return campaign::kExitBadInput;
  }
  if (show_version) {
    std::printf("%s\n", VersionText().c_str());
    return 0;
  }
  if (cli.get_subcommands().empty()) {
    spdlog::error("a command is required: run, sweep, resume, rerun or status (vibrobed --help)");
    return campaign::kExitBadInput;
  }
  if (verbose && quiet) {
    spdlog::error("-v and -q contradict each other");
    return campaign::kExitBadInput;
  }
  spdlog::set_level(verbose ? spdlog::level::debug : quiet ? spdlog::level::warn : spdlog::level::info);
  const std::string command_line = JoinArgs(argc, argv);
  spdlog::debug("{}", VersionText());
  spdlog::debug("command line: {}", command_line);
  try {  // a bad VIBROBED_LANES is bad input, found here rather than in the first step
    spdlog::debug("force kernels: {}", vibrobed::LanePathName(vibrobed::ActiveLanePath()));
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "vibrobed: %s\n", e.what());
    return campaign::kExitBadInput;
  }
  if (run_cmd->parsed()) {
    if (*seed_opt) run.seed = std::stoll(seed);  // in range: CheckSeed
    if (*run_out_opt) run.out = run_out;
    run.command_line = command_line;
    return app::RunOneCase(run);
  }
  if (status_cmd->parsed()) return app::PrintStatus(archive_path, status_json);
  if (verify_cmd->parsed()) return app::VerifyArchive(archive_path);

  if (sweep_cmd->parsed() && dry_run) {
    return campaign::DryRun(campaign_file, *sweep_out_opt ? std::optional<std::string>(sweep_out) : std::nullopt);
  }
  if (rerun_cmd->parsed() && !*failed_opt && !*case_opt && !*where_opt && !*corrupt_opt) {
    spdlog::error("rerun needs --failed, --case ID..., --where EXPR or --corrupt");
    return campaign::kExitBadInput;
  }
  // The runner reads an empty expression as "no --where"; given explicitly, it is an error.
  if (rerun_cmd->parsed() && *where_opt && selection.where.empty()) {
    spdlog::error("--where '': empty expression");
    return campaign::kExitBadInput;
  }
  for (const auto& kv : selection.set) spdlog::debug("rerun override {}", kv);
  runner.command_line = command_line;
  // A singleton that refuses its input does so before MPI_Init. Open MPI 4.1's
  // singleton teardown races: MPI_Finalize unloads components while the
  // orted connection's event thread can still run in them, a segfault after the
  // refusal's line in about 1 run in 30 under load. Under a launcher the
  // collective checks below refuse (rank 0 prints) and no orted is forked.
  if (!StartedByMpiLauncher()) {
    const std::optional<std::string> out = *sweep_out_opt ? std::optional<std::string>(sweep_out) : std::nullopt;
    const std::string refusal = sweep_cmd->parsed()    ? campaign::PreflightSweep(campaign_file, out)
                                : resume_cmd->parsed() ? campaign::PreflightResume(archive_path)
                                : extend_cmd->parsed() ? campaign::PreflightExtend(archive_path, campaign_file)
                                                       : campaign::PreflightRerun(archive_path, selection);
    if (!refusal.empty()) {
      std::fprintf(stderr, "vibrobed: %s\n", refusal.c_str());
      return campaign::kExitBadInput;
    }
  }
  boost::mpi::environment env(boost::mpi::threading::single, true);
  boost::mpi::communicator world;
  if (sweep_cmd->parsed()) {
    return campaign::Sweep(world, campaign_file, *sweep_out_opt ? std::optional<std::string>(sweep_out) : std::nullopt,
                           runner);
  }
  if (resume_cmd->parsed()) return campaign::Resume(world, archive_path, runner);
  if (extend_cmd->parsed()) return campaign::Extend(world, archive_path, campaign_file, runner);
  return campaign::Rerun(world, archive_path, selection, runner);
}

}  // namespace

// Every command reports its own errors and exit code; what escapes is a bug,
// reported in one line with exit code 1 instead of std::terminate's abort.
int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vibrobed: internal error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "vibrobed: internal error (unknown exception)\n");
  }
  return vibrobed::campaign::kExitInternal;
}
