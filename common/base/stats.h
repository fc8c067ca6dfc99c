// Summaries of repeated measurements (runs over seeds, timings).
#pragma once

#include <vector>

namespace shoal {

// 0 for none; the mean of the middle two for an even count.
double Median(std::vector<double> v);

}  // namespace shoal
