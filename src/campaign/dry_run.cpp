// vibrobed sweep --dry-run: the plan of a campaign, with nothing created.
#include <algorithm>
#include <cstdio>

#include "campaign_plan.hpp"
#include "progress.hpp"
#include "vibrobed/campaign/runner.hpp"

namespace vibrobed::campaign {

int DryRun(const std::string& campaign_file, const std::optional<std::string>& out) {
  try {
    const scene::CampaignDef def = scene::LoadCampaign(campaign_file);
    const CampaignContext ctx = PlanCampaign(def);
    const archive::Layout& l = ctx.layout;
    std::size_t requested = 0, unbuildable = 0;
    double cost = 0, max_cost = 0;
    for (std::size_t c = 0; c < ctx.plans.size(); ++c) {
      if (ctx.plans[c].reserved) continue;
      ++requested;
      cost += ctx.cost[c];
      max_cost = std::max(max_cost, ctx.cost[c]);
      if (ctx.cost[c] <= 0) ++unbuildable;
    }
    double all_cost = 0;
    for (double c : ctx.cost) all_cost += c;
    std::printf("dry run of campaign '%s' (%s): nothing is created\n", def.name.c_str(), campaign_file.c_str());
    std::printf("archive   %s, about %.1f MiB\n", out.value_or(def.output).c_str(),
                static_cast<double>(EstimatedArchiveBytes(l)) / (1 << 20));
    std::printf("grid      %lld grid points", static_cast<long long>(l.grid_points));
    if (def.axes.empty()) std::printf(" (no axes: the scene alone)");
    std::printf("\n");
    for (const auto& axis : def.axes) {
      std::string values;
      for (const auto& v : axis.values) values += (values.empty() ? "" : ", ") + v.toml_text;
      std::printf("  axis    %s = [%s] (%zu values)\n", axis.key.c_str(), values.c_str(), axis.values.size());
    }
    for (const scene::SceneSetting& s : def.set)
      std::printf("  set     %s = %s\n", s.key.c_str(), s.value.text().c_str());
    if (!def.overrides.empty()) std::printf("  %zu [[override]] table(s)\n", def.overrides.size());
    if (def.adaptive.enabled) {
      const auto& a = def.adaptive;
      std::printf(
          "replicas  adaptive: %d per grid point first, then +%d per round up to %d while the sem of delta z > %g",
          a.min_replicas, a.batch, a.max_replicas, a.target_sem_delta_z);
      if (a.target_sem_I > 0) std::printf(" or the sem of I > %g", a.target_sem_I);
      std::printf("; a grid point stops after %d failed replicas\n",
                  a.max_failures >= 0 ? a.max_failures : std::max(2, a.max_replicas / 4));
      std::printf("cases     %zu in the first round, at most %lld (%lld rows in the archive)\n", requested,
                  static_cast<long long>(l.cases), static_cast<long long>(l.cases));
    } else {
      std::printf("replicas  %d per grid point, campaign seed %llu\n", def.replicas,
                  static_cast<unsigned long long>(def.seed));
      std::printf("cases     %zu\n", requested);
    }
    if (unbuildable)
      std::printf("warning   %zu case(s) have a scene that fails to build: they will fail\n", unbuildable);
    const double one_worker_s = cost / kPlanThroughput;
    std::printf("cost      %.3g sub-particle steps (largest case %.3g)", cost, max_cost);
    if (def.adaptive.enabled) std::printf(", at most %.3g", all_cost);
    std::printf("\n");
    std::printf(
        "time      about %s on one worker, %s on 4 workers (mpirun -n 5), at %.0f M sub-particle steps/s "
        "per worker (docs/PERFORMANCE.md; a loaded machine is slower)\n",
        FormatDuration(one_worker_s).c_str(),
        FormatDuration(std::max(one_worker_s / 4, max_cost / kPlanThroughput)).c_str(), kPlanThroughput / 1e6);
    return kExitDone;
  } catch (const scene::InputError& e) {
    std::fprintf(stderr, "vibrobed: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace vibrobed::campaign
