// Shared pieces of the shoal command-line tool: reports as JSON, plots made
// from them by the matplotlib scripts in tools/plot/, and command plumbing.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/base/utc.h"
#include "common/formation/formation.h"
#include "common/ga/elite_ga.h"

namespace shoal::cli {


void WriteJson(const std::string& path, const nlohmann::json& j);
// Runs tools/plot/SCRIPT on the JSON report; returns false (and says why on
// stderr) if the plot could not be made. The report itself is never lost.
bool Plot(const std::string& script, const std::string& json_path, const std::string& out_prefix);

nlohmann::json HistoryToJson(const std::vector<ga::GenerationStats>& h);
nlohmann::json FormationToJson(const formation::FormationResult& r, bool series);

// Prints a plain text table; columns padded to the widest cell.
void PrintTable(const std::vector<std::vector<std::string>>& rows);
std::string Fixed(double v, int decimals);
// 0 for none; the mean of the middle two for an even count.
double Median(std::vector<double> v);

}  // namespace shoal::cli
