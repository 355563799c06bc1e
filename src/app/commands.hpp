// The vibrobed subcommands. Each returns the process exit code.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace vibrobed::app {

struct RunOptions {
  std::string scene_file;
  std::vector<std::string> overrides;  // "section.key=value"
  std::optional<long long> seed;
  bool json = false;
  std::optional<std::string> out;  // archive of one case
  std::string command_line;
};

int RunOneCase(const RunOptions& options);
int PrintStatus(const std::string& archive_path, bool json);
// vibrobed verify: one line per committed row whose data no longer match its checksum.
inline constexpr int kExitCorruptRows = 5;
int VerifyArchive(const std::string& archive_path);

}  // namespace vibrobed::app
