#include "services/main/scenario_flags.h"

namespace shoal::service {

void AddCommonFlags(CLI::App& app, CommonFlags* f) {
  AddEventLogOption(app, &f->event_log);
  AddSetOption(app, &f->sets);
  AddDdsOptions(app, &f->dds);
}

ServiceScenario LoadServiceScenario(const CLI::App& app, const std::string& path, CommonFlags* f) {
  ServiceScenario out{config::LoadScenario(path), {}};
  for (const std::string& text : f->sets) config::ApplyOverrides(text, &out.s);
  out.d = config::ToDistributedParams(out.s.msg.distributed(), out.s.source->Nested(out.s.msg, "distributed"));
  TakeScenarioDds(app.count("--domain") > 0, out.d.domain, out.d.security, out.d.security_where, &f->dds);
  return out;
}

}  // namespace shoal::service
