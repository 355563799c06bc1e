// Axis values as written in the campaign. /grid/params stores a boolean or
// string axis value as its index in the axis (docs/ARCHIVE.md); printers and
// `rerun --where` use these texts so that users see and write the value.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::archive {
class Archive;
}

namespace vibrobed::campaign {

// Axis key -> each value by index as text (true, flat: a string without its
// quotes; "" for a number), only for axes with a non-numeric value.
using AxisTexts = std::map<std::string, std::vector<std::string>>;

AxisTexts AxisValueTexts(const scene::CampaignDef& def);

// The same from the campaign text stored in the archive; empty (numbers are
// shown) when it is missing or no longer parses.
AxisTexts ArchiveAxisTexts(const archive::Archive& archive);

// How a stored /grid/params value of axis `key` reads: `false`, `flat`, or
// the number ({:g}).
std::string AxisValueText(const AxisTexts& texts, const std::string& key, double stored);

}  // namespace vibrobed::campaign
