// Shared pieces of the shoal command-line tool: reports as JSON, plots made
// from them by the matplotlib scripts in tools/plot/, and command plumbing.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/base/stats.h"
#include "common/base/text.h"
#include "common/base/utc.h"
#include "common/formation/formation.h"
#include "common/ga/elite_ga.h"

namespace shoal::cli {


void WriteJson(const std::string& path, const nlohmann::json& j);
// A file shoal ships beside its binaries ("plot/plot_train.py",
// "data/follower.txtpb"): in the build tree or an install, never the sources.
// Throws std::runtime_error naming where it looked.
std::string DataFile(const std::string& relative);
// Runs tools/plot/SCRIPT on the JSON report; returns false (and says why on
// stderr) if the plot could not be made. The report itself is never lost.
bool Plot(const std::string& script, const std::string& json_path, const std::string& out_prefix);

// Points as {"x": [...], "y": [...]}, as the plot scripts read them.
nlohmann::json Points(const std::vector<sim::Vec2>& v);
nlohmann::json HistoryToJson(const std::vector<ga::GenerationStats>& h);
nlohmann::json FormationToJson(const formation::FormationResult& r, bool series);

// Prints a plain text table; columns padded to the widest cell.
// (Fixed and Median are common/base's.)
void PrintTable(const std::vector<std::vector<std::string>>& rows);

}  // namespace shoal::cli
