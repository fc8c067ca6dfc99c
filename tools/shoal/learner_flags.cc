#include "tools/shoal/learner_flags.h"

namespace shoal::cli {
namespace {

// "sensor prediction, cluster graph: " for an option of those learners.
std::string Whose(const learn::LearnerOption& o) {
  std::string s;
  for (const auto& name : o.learners) {
    std::string spoken = name;
    for (char& c : spoken)
      if (c == '-') c = ' ';
    s += (s.empty() ? "" : ", ") + spoken;
  }
  return s.empty() ? s : s + ": ";
}

}  // namespace

void LearnerFlags::AddTo(CLI::App* cmd) {
  using Kind = learn::LearnerOption::Kind;
  const learn::LearnerParams defaults;
  for (const learn::LearnerOption& o : learn::LearnerOptions()) {
    const std::string dflt = o.DefaultText();
    const std::string help = Whose(o) + o.help + (dflt.empty() ? "" : " " + dflt);
    const std::string first = o.learners.empty() ? std::string() : o.learners.front();
    CLI::Option* opt = nullptr;
    size_t slot = 0;
    switch (o.kind) {
      case Kind::kInt:
        slot = ints_.size();
        ints_.push_back(static_cast<int>(o.get(defaults, first)));
        opt = cmd->add_option(o.flag, ints_.back(), help);
        break;
      case Kind::kDouble:
        slot = doubles_.size();
        doubles_.push_back(o.get(defaults, first));
        opt = cmd->add_option(o.flag, doubles_.back(), help);
        break;
      case Kind::kFlag:
        slot = flags_.size();
        flags_.push_back(o.get(defaults, first) != 0);
        opt = cmd->add_flag(o.negation.empty() ? o.flag : o.flag + ",!" + o.negation, flags_.back(), help);
        break;
    }
    bound_.push_back({&o, opt, slot});
  }
}

std::vector<std::string> LearnerFlags::Given() const {
  std::vector<std::string> given;
  for (const Bound& b : bound_)
    if (b.cli->count() > 0) given.push_back(b.option->flag);
  return given;
}

learn::LearnerParams LearnerFlags::Params(const learn::LearnerParams& base) const {
  using Kind = learn::LearnerOption::Kind;
  learn::LearnerParams p = base;
  for (const Bound& b : bound_) {
    if (b.cli->count() == 0) continue;
    const double v = b.option->kind == Kind::kInt      ? ints_[b.slot]
                     : b.option->kind == Kind::kDouble ? doubles_[b.slot]
                                                       : (flags_[b.slot] ? 1.0 : 0.0);
    b.option->set(p, v);
  }
  return p;
}

}  // namespace shoal::cli
