// Wall-clock time as text, for the "created" fields of reports and files.
#pragma once

#include <string>

namespace shoal {

// Now, as ISO 8601 UTC to the second: "2026-12-13T01:22:44Z".
std::string NowUtc();

}  // namespace shoal
