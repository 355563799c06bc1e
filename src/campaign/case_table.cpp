#include "case_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "vibrobed/core/random.hpp"

namespace vibrobed::campaign {

std::string CanonicalParams(const scene::CampaignDef& campaign, const std::vector<int>& value_index) {
  std::vector<std::string> lines;
  for (std::size_t a = 0; a < campaign.axes.size(); ++a) {
    const scene::AxisValue& v = campaign.axes[a].values[static_cast<std::size_t>(value_index[a])];
    lines.push_back(campaign.axes[a].key + "=" + (v.is_number ? fmt::format("{}", v.number) : v.toml_text));
  }
  std::sort(lines.begin(), lines.end());
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

namespace {

// The grid in mixed radix, first axis slowest: value indices per grid point.
std::vector<std::vector<int>> FullGrid(const scene::CampaignDef& campaign) {
  std::int64_t grid_points = 1;
  for (const auto& axis : campaign.axes) grid_points *= static_cast<std::int64_t>(axis.values.size());
  std::vector<std::vector<int>> grid;
  std::vector<int> index(campaign.axes.size(), 0);
  for (std::int64_t g = 0; g < grid_points; ++g) {
    std::int64_t rest = g;
    for (std::size_t a = campaign.axes.size(); a-- > 0;) {
      const auto n = static_cast<std::int64_t>(campaign.axes[a].values.size());
      index[a] = static_cast<int>(rest % n);
      rest /= n;
    }
    grid.push_back(index);
  }
  return grid;
}

std::vector<double> ParamsOf(const scene::CampaignDef& campaign, const std::vector<int>& index) {
  std::vector<double> params;
  for (std::size_t a = 0; a < campaign.axes.size(); ++a) params.push_back(campaign.axes[a].values[index[a]].number);
  return params;
}

}  // namespace

CaseTable ExpandCases(const scene::CampaignDef& campaign, const ExistingRows* existing) {
  CaseTable table;
  const std::vector<std::vector<int>> full = FullGrid(campaign);
  std::vector<std::vector<double>> full_params;
  full_params.reserve(full.size());
  for (const auto& index : full) full_params.push_back(ParamsOf(campaign, index));
  // Grid order: the existing grid points first, as they are, then the rest.
  std::vector<std::size_t> order;
  std::vector<bool> taken(full.size(), false);
  if (existing != nullptr) {
    for (const auto& params : existing->grid_params) {
      std::size_t k = 0;
      while (k < full.size() &&
             !(full_params[k].size() == params.size() &&
               std::equal(params.begin(), params.end(), full_params[k].begin(),
                          [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); }))) {
        ++k;
      }
      if (k == full.size() || taken[k]) {
        throw std::invalid_argument("a grid point of the archive is not on the campaign's axes");
      }
      taken[k] = true;
      order.push_back(k);
    }
  }
  for (std::size_t k = 0; k < full.size(); ++k) {
    if (!taken[k]) order.push_back(k);
  }
  std::vector<std::string> identity;
  for (std::size_t k : order) {
    table.grid_params.push_back(full_params[k]);
    identity.push_back(CanonicalParams(campaign, full[k]));
  }
  auto add = [&](std::int64_t g, int r) {
    PlannedCase c;
    c.case_id = static_cast<std::int64_t>(table.cases.size());
    c.grid_index = g;
    c.replica = r;
    c.seed = campaign.case_seed ? *campaign.case_seed : CaseSeed(campaign.seed, identity[static_cast<std::size_t>(g)], r);
    c.value_index = full[order[static_cast<std::size_t>(g)]];
    table.cases.push_back(c);
  };
  const int rows = campaign.RowsPerGridPoint();
  std::vector<std::vector<bool>> have(order.size(), std::vector<bool>(static_cast<std::size_t>(rows), false));
  if (existing != nullptr) {
    for (std::size_t c = 0; c < existing->grid_index.size(); ++c) {
      const std::int64_t g = existing->grid_index[c];
      const int r = existing->replica[c];
      if (g < 0 || g >= static_cast<std::int64_t>(order.size()) || r < 0 || r >= rows ||
          have[static_cast<std::size_t>(g)][static_cast<std::size_t>(r)]) {
        throw std::invalid_argument("case row " + std::to_string(c) + " of the archive is not a case of the campaign");
      }
      have[static_cast<std::size_t>(g)][static_cast<std::size_t>(r)] = true;
      add(g, r);
    }
  }
  for (std::size_t g = 0; g < order.size(); ++g) {
    for (int r = 0; r < rows; ++r) {
      if (!have[g][static_cast<std::size_t>(r)]) add(static_cast<std::int64_t>(g), r);
    }
  }
  return table;
}

SceneDef BuildCaseScene(const scene::CampaignDef& campaign, const PlannedCase& planned,
                        const std::vector<std::pair<std::string, std::string>>& extra) {
  return scene::BuildCaseScene(campaign, planned.value_index, planned.seed, extra);
}

}  // namespace vibrobed::campaign
