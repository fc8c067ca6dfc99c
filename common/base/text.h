// Numbers as people read them in tables and one-line reports.
#pragma once

#include <string>

namespace shoal {

// `v` with exactly `decimals` digits after the point ("%.*f").
std::string Fixed(double v, int decimals);

// A number as the text format reads it back exactly: every digit a double
// holds (std::to_string rounds 1e-7 to 0.000000), nan and -inf spelt out so
// that a range check sees them.
std::string TextNumber(double v);

}  // namespace shoal
