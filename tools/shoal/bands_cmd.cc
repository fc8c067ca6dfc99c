// shoal bands: the band plan of a formation (§4.1.4, Tables 4.3 and 4.4) —
// which band each robot chirps in, and its harmonics — or a check of a plan
// someone wrote by hand.
#include <iostream>

#include "common/acoustics/band_plan.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/report.h"

namespace shoal::cli {

void AddBands(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("bands", "Band plan: a chirp band per robot, clear of each other's harmonics (Tables 4.3, 4.4)");
  struct Opts {
    acoustics::BandPlanParams p;
    int robots = 0;
    std::vector<std::string> check;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--robots", o->robots, "Robots to place (default: as many as fit)")->check(CLI::PositiveNumber)->excludes(
      cmd->add_option("--check", o->check, "Check these bands instead, LO-HI each (e.g. 300-500 700-900)"));
  cmd->add_option("--lo", o->p.range_lo, "Usable range from, Hz")->capture_default_str();
  cmd->add_option("--hi", o->p.range_hi, "Usable range to, Hz")->capture_default_str();
  cmd->add_option("--width", o->p.width, "Band width, Hz")->capture_default_str();
  cmd->add_option("--guard", o->p.guard, "Gap to other bands and harmonics, Hz")->capture_default_str();
  cmd->add_option("--harmonics", o->p.harmonics, "Avoid harmonics up to: 1 (none, Table 4.4), 2 (Table 4.3), 3");
  cmd->add_flag("--json", o->json, "Print the plan as JSON");
  cmd->callback([o, run] {
    *run = [o] {
      std::vector<acoustics::Band> bands;
      if (!o->check.empty()) {
        for (const auto& t : o->check) {
          try {
            bands.push_back(acoustics::ParseBand(t));
          } catch (const std::invalid_argument& e) {
            throw std::invalid_argument(std::string("--check ") + e.what());
          }
        }
        const std::string why = acoustics::CheckPlan(bands, o->p);
        if (!why.empty()) throw std::invalid_argument("--check: " + why);
      } else {
        bands = o->robots > 0 ? acoustics::PlanBands(o->robots, o->p) : acoustics::FitBands(o->p);
      }
      if (o->json) {
        nlohmann::json j = nlohmann::json::array();
        for (size_t i = 0; i < bands.size(); ++i)
          j.push_back({{"robot", i}, {"lo_hz", bands[i].lo}, {"hi_hz", bands[i].hi}});
        std::cout << j.dump(1) << "\n";
        return 0;
      }
      std::vector<std::vector<std::string>> rows = {{"robot", "band [Hz]", "2nd harmonic [Hz]", "3rd harmonic [Hz]"}};
      for (size_t i = 0; i < bands.size(); ++i) {
        auto range = [](const acoustics::Band& b) { return Fixed(b.lo, 0) + "-" + Fixed(b.hi, 0); };
        rows.push_back({std::to_string(i), range(bands[i]), range(acoustics::Harmonic(bands[i], 2)),
                        range(acoustics::Harmonic(bands[i], 3))});
      }
      std::cout << (o->check.empty() ? "" : "the plan keeps every rule: ") << bands.size() << " band(s) in "
                << Fixed(o->p.range_lo, 0) << "-" << Fixed(o->p.range_hi, 0) << " Hz, " << Fixed(o->p.width, 0)
                << " Hz wide, " << Fixed(o->p.guard, 0) << " Hz apart"
                << (o->p.harmonics > 1 ? ", clear of harmonics up to the " + std::string(o->p.harmonics == 2 ? "2nd" : "3rd") : "")
                << "\n";
      PrintTable(rows);
      return 0;
    };
  });
}

}  // namespace shoal::cli
