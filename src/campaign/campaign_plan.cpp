#include "campaign_plan.hpp"

#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "adaptive.hpp"
#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/core/measure/flow_tracker.hpp"

namespace vibrobed::campaign {
namespace fs = std::filesystem;

CampaignContext PlanCampaign(const scene::CampaignDef& def, const ExistingRows* existing) {
  CampaignContext ctx;
  ctx.def = def;
  ctx.table = ExpandCases(def, existing);
  const std::size_t n = ctx.table.cases.size();
  ctx.cost.assign(n, 0.0);
  ctx.layout.cases = static_cast<std::int64_t>(n);
  ctx.layout.grid_points = static_cast<std::int64_t>(ctx.table.grid_params.size());
  ctx.layout.replicas = def.RowsPerGridPoint();
  if (def.adaptive.enabled) ctx.layout.adaptive_rounds = AdaptiveRounds(def.adaptive);
  for (const auto& axis : def.axes) ctx.layout.axis_keys.push_back(axis.key);
  for (std::size_t c = 0; c < n; ++c) {
    const PlannedCase& pc = ctx.table.cases[c];
    archive::CasePlan plan;
    plan.grid_index = pc.grid_index;
    plan.replica = pc.replica;
    plan.seed = pc.seed;
    plan.reserved = def.adaptive.enabled && pc.replica >= def.adaptive.min_replicas;
    plan.params = ctx.table.grid_params[static_cast<std::size_t>(pc.grid_index)];
    plan.gamma = plan.omega = plan.dc = std::nan("");
    try {
      const SceneDef s = BuildCaseScene(def, pc);
      plan.gamma = s.drive.gamma;
      plan.omega = s.drive.omega;
      plan.dc = s.tube.enabled ? s.tube.dc : std::nan("");
      ctx.cost[c] = EstimatedCaseCost(s);
      const int periods = static_cast<int>(std::max(1L, std::lround(s.run.periods)));
      ctx.layout.max_periods = std::max(ctx.layout.max_periods, periods);
      ctx.layout.max_window = std::max(ctx.layout.max_window, periods - std::min(s.run.transient_periods, periods - 1));
      FlowTracker flow(s);
      ctx.layout.flow_nx = std::max(ctx.layout.flow_nx, flow.nx());
      ctx.layout.flow_nz = std::max(ctx.layout.flow_nz, flow.nz());
      const std::int64_t subs =
          static_cast<std::int64_t>(s.grains.count) * (s.grains.shape == GrainShape::kPoeschel ? 5 : 1);
      ctx.layout.sub_particles = std::max(ctx.layout.sub_particles, subs);
      if (s.measure.snapshot_every > 0) {
        const int per = static_cast<int>(std::max<std::size_t>(1, s.measure.snapshot_phases.size()));
        ctx.layout.snapshot_frames =
            std::max(ctx.layout.snapshot_frames, (periods / s.measure.snapshot_every + 1) * per);
      }
    } catch (const std::exception&) {
      // Recorded as a failed case when it runs.
    }
    ctx.plans.push_back(plan);
  }
  ctx.layout.attempt_capacity = static_cast<std::int64_t>(2 * n + 64);
  return ctx;
}

std::string CheckWritableTarget(const std::string& path, std::uintmax_t bytes_needed) {
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return "output directory '" + dir.string() + "' does not exist";
  if (::access(dir.c_str(), W_OK) != 0) return "output directory '" + dir.string() + "' is not writable";
  struct statvfs vfs {};
  if (::statvfs(dir.c_str(), &vfs) == 0) {
    const std::uintmax_t free_bytes = static_cast<std::uintmax_t>(vfs.f_bavail) * vfs.f_frsize;
    if (free_bytes < bytes_needed) {
      return "not enough free space in '" + dir.string() + "': the archive needs about " +
             std::to_string(bytes_needed >> 20) + " MiB, " + std::to_string(free_bytes >> 20) + " MiB free";
    }
  }
  return "";
}

std::uintmax_t EstimatedArchiveBytes(const archive::Layout& l) {
  // In std::uintmax_t throughout: frames x sub-particles overflows an int for large snapshot archives.
  const auto u = [](auto v) { return static_cast<std::uintmax_t>(v); };
  const std::uintmax_t per_case =
      8 * (80 + 4 * u(l.max_periods) + 2 * u(l.max_window) + 4 * u(l.flow_nx) * u(l.flow_nz) +
           2 * u(l.snapshot_frames) + 4 * u(l.snapshot_frames) * u(l.sub_particles)) +
      archive::kReasonLength + archive::kHostLength;
  return (per_case * static_cast<std::uintmax_t>(l.cases) + (1u << 20)) * 11 / 10;
}

}  // namespace vibrobed::campaign
