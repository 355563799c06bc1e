// A testing seam: VIBROBED_TEST_PAUSE="create=0.5,finalise=0.5" makes the
// runner sleep that many seconds at the named point, so the chaos test can
// kill -9 a job while the archive is being created or finalised. A value
// that is an absolute path ("finalise=/tmp/gate") holds the runner there
// until that file exists (at most 300 s). Unset (the normal case) it costs
// one getenv per point.
#pragma once

#include <string_view>

namespace vibrobed::campaign {

// Points: "create" (datasets created, not yet flushed or renamed),
// "finalise" (aggregates written, archive not yet closed).
void TestPause(std::string_view point);

}  // namespace vibrobed::campaign
