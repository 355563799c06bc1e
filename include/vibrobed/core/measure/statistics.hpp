// Small statistics helpers for measurement series.
#pragma once

#include <vector>

namespace vibrobed {

struct MeanSem {
  double mean;
  double sem;
  int n;  // samples used
};

// Mean of the finite samples with a block-averaged standard error: the series
// is cut into blocks of `block` samples (whole blocks only) and the sem is the
// spread of the block means over sqrt(blocks). NaN sem with fewer than 2 blocks.
MeanSem BlockMean(const std::vector<double>& series, int block);

// Mean, sample standard deviation and standard error over independent samples.
struct SampleStats {
  double mean;
  double sd;
  double sem;
  int n;
};
SampleStats Describe(const std::vector<double>& samples);

}  // namespace vibrobed
