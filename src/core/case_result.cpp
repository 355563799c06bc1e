#include "vibrobed/core/case_result.hpp"

namespace vibrobed {

const char* StatusName(CaseStatus status) {
  switch (status) {
    case CaseStatus::kPending:
      return "pending";
    case CaseStatus::kRunning:
      return "running";
    case CaseStatus::kDone:
      return "done";
    case CaseStatus::kFailed:
      return "failed";
    case CaseStatus::kReserved:
      return "reserved";
  }
  return "unknown";
}

}  // namespace vibrobed
