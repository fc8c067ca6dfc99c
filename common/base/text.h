// Numbers as people read them in tables and one-line reports.
#pragma once

#include <string>

namespace shoal {

// `v` with exactly `decimals` digits after the point ("%.*f").
std::string Fixed(double v, int decimals);

}  // namespace shoal
