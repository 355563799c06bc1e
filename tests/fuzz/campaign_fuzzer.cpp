// libFuzzer target: campaign files. Built only with -DVIBROBED_FUZZ=ON and clang.
#include "parser_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vibrobed::fuzz::FuzzCampaign(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
