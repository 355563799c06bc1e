// vibrobed: vibrated-bed DEM campaigns. Subcommands: run, sweep, resume, rerun, status, verify.
#include <CLI/CLI.hpp>
#include <boost/mpi/communicator.hpp>
#include <boost/mpi/environment.hpp>
#include <cstdio>

#include "commands.hpp"
#include "vibrobed/campaign/runner.hpp"

namespace {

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
  long long seed = 0;
  auto* run_cmd = cli.add_subcommand("run", "run one case of a scene");
  run_cmd->add_option("scene", run.scene_file, "scene file (TOML)")->required();
  run_cmd->add_option("--set", run.overrides, "override a scene key: section.key=value (repeatable)");
  auto* seed_opt = run_cmd->add_option("--seed", seed, "initial-state seed (same as --set run.seed=N)");
  run_cmd->add_flag("--json", run.json, "print a one-line JSON summary on stdout");
  std::string run_out;
  auto* run_out_opt = run_cmd->add_option("--out", run_out, "write the case as an archive of one case");

  std::string campaign_file, sweep_out, archive_path;
  campaign::RunnerOptions runner;
  auto add_runner_options = [&](CLI::App* cmd) {
    cmd->add_option("--grace", runner.grace_s, "seconds running cases may continue after SIGTERM/SIGUSR1")
        ->capture_default_str();
    cmd->add_option("--progress-interval", runner.progress_interval_s, "seconds between progress lines")
        ->capture_default_str();
  };
  auto* sweep_cmd = cli.add_subcommand("sweep", "run a campaign (use under mpirun; rank 0 schedules)");
  sweep_cmd->add_option("campaign", campaign_file, "campaign file (TOML)")->required();
  auto* sweep_out_opt = sweep_cmd->add_option("--out", sweep_out, "archive path (default: the campaign's output)");
  add_runner_options(sweep_cmd);

  auto* resume_cmd = cli.add_subcommand("resume", "continue an interrupted campaign (its pending and running cases)");
  resume_cmd->add_option("archive", archive_path, "campaign archive")->required();
  add_runner_options(resume_cmd);

  campaign::RerunSelection selection;
  auto* rerun_cmd = cli.add_subcommand("rerun", "rerun cases into the same archive and recompute the aggregates");
  rerun_cmd->add_option("archive", archive_path, "campaign archive")->required();
  auto* failed_opt = rerun_cmd->add_flag("--failed", selection.failed, "rerun every failed case");
  auto* case_opt = rerun_cmd->add_option("--case", selection.case_ids, "rerun these case ids");
  auto* corrupt_opt = rerun_cmd->add_flag(
      "--corrupt", selection.corrupt, "rerun every committed case whose data no longer match its row checksum");
  auto* where_opt =
      rerun_cmd->add_option("--where", selection.where, "rerun cases matching, e.g. 'gamma==7 && omega==3'");
  add_runner_options(rerun_cmd);

  auto* verify_cmd = cli.add_subcommand(
      "verify", "check every committed case row against its checksum (exit 0 clean, 5 mismatches; no MPI needed)");
  verify_cmd->add_option("archive", archive_path, "campaign archive")->required();

  bool status_json = false;
  auto* status_cmd = cli.add_subcommand("status", "progress, failures and aggregates of an archive (no MPI needed)");
  status_cmd->add_option("archive", archive_path, "campaign archive")->required();
  status_cmd->add_flag("--json", status_json, "machine-readable output");

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? 0 : campaign::kExitBadInput;
  }
  const std::string command_line = JoinArgs(argc, argv);
  if (run_cmd->parsed()) {
    if (*seed_opt) run.seed = seed;
    if (*run_out_opt) run.out = run_out;
    run.command_line = command_line;
    return app::RunOneCase(run);
  }
  if (status_cmd->parsed()) return app::PrintStatus(archive_path, status_json);
  if (verify_cmd->parsed()) return app::VerifyArchive(archive_path);

  if (rerun_cmd->parsed() && !*failed_opt && !*case_opt && !*where_opt && !*corrupt_opt) {
    std::fprintf(stderr, "vibrobed: rerun needs --failed, --case ID..., --where EXPR or --corrupt\n");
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
  return campaign::Rerun(world, archive_path, selection, runner);
}
