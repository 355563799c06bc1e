// vibrobed: vibrated-bed DEM campaigns. Subcommands: run, sweep, resume, rerun, status.
#include <CLI/CLI.hpp>
#include <boost/mpi/communicator.hpp>
#include <boost/mpi/environment.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "commands.hpp"
#include "shown.hpp"
#include "vibrobed/campaign/runner.hpp"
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

std::string JoinArgs(int argc, char** argv) {
  std::string s;
  for (int k = 0; k < argc; ++k) s += (k ? " " : "") + std::string(argv[k]);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vibrobed;
  CLI::App cli{"vibrobed: a vibrated bed of composite grains with a tube (Maeno 1995), in campaigns"};
  cli.require_subcommand(1);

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
  auto* where_opt =
      rerun_cmd->add_option("--where", selection.where, "rerun cases matching, e.g. 'gamma==7 && omega==3'");
  add_runner_options(rerun_cmd);

  bool status_json = false;
  auto* status_cmd = cli.add_subcommand("status", "progress, failures and aggregates of an archive (no MPI needed)");
  status_cmd->add_option("archive", archive_path, "campaign archive")->required();
  status_cmd->add_flag("--json", status_json, "machine-readable output");

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);  // --help
    std::fprintf(stderr, "vibrobed: %s (see --help)\n", Shown(e.what()).c_str());
    return campaign::kExitBadInput;
  }
  const std::string command_line = JoinArgs(argc, argv);
  if (run_cmd->parsed()) {
    if (*seed_opt) run.seed = std::stoll(seed);  // in range: CheckSeed
    if (*run_out_opt) run.out = run_out;
    run.command_line = command_line;
    return app::RunOneCase(run);
  }
  if (status_cmd->parsed()) return app::PrintStatus(archive_path, status_json);

  if (rerun_cmd->parsed() && !*failed_opt && !*case_opt && !*where_opt) {
    std::fprintf(stderr, "vibrobed: rerun needs --failed, --case ID... or --where EXPR\n");
    return campaign::kExitBadInput;
  }
  // The runner reads an empty expression as "no --where"; given explicitly, it is an error.
  if (rerun_cmd->parsed() && *where_opt && selection.where.empty()) {
    std::fprintf(stderr, "vibrobed: --where '': empty expression\n");
    return campaign::kExitBadInput;
  }
  runner.command_line = command_line;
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
