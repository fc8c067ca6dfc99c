#include "common/observer/graph_observer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace shoal::observer {
namespace {

constexpr int kFeatures = 4;  // L, R, I, A per pair, as the cluster graph codes a situation

void Check(bool ok, const char* field, double value, const char* expected) {
  if (!ok) {
    char v[32];
    std::snprintf(v, sizeof v, "%g", value);
    throw std::invalid_argument(std::string("observer.") + field + " = " + v + ": expected " + expected);
  }
}

bool Fraction(double v) { return v > 0 && v < 1; }
bool Seconds(double v) { return std::isfinite(v) && v > 0 && v <= 3600; }

}  // namespace

void ObserverParams::Validate() const {
  Check(Fraction(locate_similarity), "locate_similarity", locate_similarity, "0 < s < 1");
  Check(Fraction(predict_similarity), "predict_similarity", predict_similarity, "0 < s < 1");
  Check(Seconds(surprise_s), "surprise_s", surprise_s, "0 < s <= 3600");
  Check(Fraction(surprise_threshold), "surprise_threshold", surprise_threshold, "0 < rate < 1");
  Check(Seconds(stuck_s), "stuck_s", stuck_s, "0 < s <= 3600");
  Check(std::isfinite(level_gain) && level_gain >= 0 && level_gain < 10, "level_gain", level_gain, "0 <= fraction < 10");
  Check(Seconds(level_smoothing_s), "level_smoothing_s", level_smoothing_s, "0 < s <= 3600");
  Check(Seconds(escape_max_s), "escape_max_s", escape_max_s, "0 < s <= 3600");
  Check(Seconds(escape_window_s), "escape_window_s", escape_window_s, "0 < s <= 3600");
  Check(Fraction(postulate_spacing), "postulate_spacing", postulate_spacing, "0 < s < 1");
}

learn::ClusterGraphParams DefaultGraphParams() {
  learn::ClusterGraphParams p;
  p.situation_length = 2;
  p.balance = 0.2;
  return p;
}

const char* NodeKindName(NodeKind k) {
  switch (k) {
    case NodeKind::kExperienced: return "experienced";
    case NodeKind::kPostulated: return "postulated";
    case NodeKind::kConfirmed: return "confirmed";
    case NodeKind::kDiscarded: return "discarded";
  }
  return "?";
}

const char* OriginName(Origin o) {
  switch (o) {
    case Origin::kMemory: return "memory";
    case Origin::kMirror: return "mirror";
    case Origin::kInterpolation: return "interpolation";
    case Origin::kExtrapolation: return "extrapolation";
  }
  return "?";
}

GraphObserver::GraphObserver(const learn::ClusterGraph& g, const ObserverParams& p, double dt) : p_(p), dt_(dt) {
  p_.Validate();
  if (!(dt > 0) || !std::isfinite(dt)) throw std::invalid_argument("observer: dt = " + std::to_string(dt) + ": expected > 0");
  if (g.codebook.empty())
    throw std::invalid_argument("observer: the cluster graph is empty (no clusters); build it from a memory of at least "
                                "two situations");
  if (g.goals.empty()) throw std::invalid_argument("observer: the cluster graph has no goal cluster");
  if (g.lead_actions.size() != g.indices.size())
    throw std::invalid_argument("observer: the cluster graph has " + std::to_string(g.indices.size()) +
                                " situations but " + std::to_string(g.lead_actions.size()) + " lead actions");
  len_ = g.situation_length;
  dim_ = kFeatures * len_;
  peak_ = g.peak;
  decades_ = g.log_intensity_decades;
  goal_ = g.goals.front();
  for (const auto& c : g.codebook) {
    if (static_cast<int>(c.size()) != dim_)
      throw std::invalid_argument("observer: a cluster of " + std::to_string(c.size()) + " values; expected " +
                                  std::to_string(dim_) + " (4 per pair of a situation)");
    AddNode(c, NodeKind::kExperienced, Origin::kMemory);
  }
  nodes_[static_cast<size_t>(goal_)].goal = true;
  // One situation after another in the memory, unless ticks are missing
  // between them (a memory with pairs dropped): that step was never lived.
  const bool ticked = g.first_ticks.size() == g.indices.size();
  for (size_t j = 1; j < g.indices.size(); ++j)
    if (!ticked || g.first_ticks[j] == g.first_ticks[j - 1] + static_cast<uint64_t>(len_))
      AddEdge(g.indices[j - 1], g.indices[j], g.lead_actions[j], 1, false);
  Postulate();
  DistancesToGoal();
  bool reachable = nodes_.size() == 1;
  for (size_t c = 0; c < nodes_.size() && !reachable; ++c)
    reachable = static_cast<int>(c) != goal_ && nodes_[c].to_goal > 0;
  if (!reachable)
    throw std::invalid_argument("observer: goal cluster " + std::to_string(goal_) +
                                " is unreachable: no other cluster has a path to it in the memory");
  ring_.assign(static_cast<size_t>(dim_), 0);
  located_.assign(static_cast<size_t>(len_), -1);
  window_.assign(static_cast<size_t>(dim_), 0);
  alpha_ = 1 - std::exp(-dt / p_.surprise_s);
  level_alpha_ = 1 - std::exp(-dt / p_.level_smoothing_s);
  stuck_ticks_ = static_cast<uint64_t>(std::llround(p_.stuck_s / dt));
  escape_ticks_ = static_cast<uint64_t>(std::llround(p_.escape_max_s / dt));
  fast_alpha_ = 1 - std::exp(-dt / 0.1);
  fast_ring_.assign(static_cast<size_t>(std::max<long long>(1, std::llround(p_.escape_window_s / dt))), 0.0);
}

GraphObserver GraphObserver::FromMemoryOf(const std::string& where, std::span<const memory::SensorActionPair> memory,
                                          const learn::ClusterGraphParams& gp, const ObserverParams& p, double dt) {
  try {
    return FromMemory(memory, gp, p, dt);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
}

GraphObserver GraphObserver::FromMemory(std::span<const memory::SensorActionPair> memory,
                                        const learn::ClusterGraphParams& gp, const ObserverParams& p, double dt) {
  learn::ClusterGraph g;
  learn::ClusterGraphSet(memory, gp, &g);
  return GraphObserver(g, p, dt);
}

std::span<const double> GraphObserver::code(int c) const {
  return {codes_.data() + static_cast<size_t>(c) * static_cast<size_t>(dim_), static_cast<size_t>(dim_)};
}

int GraphObserver::AddNode(std::vector<double> v, NodeKind kind, Origin origin) {
  ObserverNode n;
  n.kind = kind;
  n.origin = origin;
  int votes[3] = {0, 0, 0};
  for (int t = 0; t < len_; ++t) {
    n.left += v[static_cast<size_t>(t * kFeatures)] / len_;
    n.right += v[static_cast<size_t>(t * kFeatures + 1)] / len_;
    n.intensity += v[static_cast<size_t>(t * kFeatures + 2)] / len_;
    ++votes[std::clamp(static_cast<int>(std::lround(v[static_cast<size_t>(t * kFeatures + 3)])), -1, 1) + 1];
  }
  n.action = static_cast<int8_t>(std::max_element(votes, votes + 3) - votes - 1);
  codes_.insert(codes_.end(), v.begin(), v.end());
  nodes_.push_back(n);
  out_.emplace_back();
  return static_cast<int>(nodes_.size()) - 1;
}

void GraphObserver::AddEdge(int from, int to, int8_t action, int count, bool postulated) {
  auto& out = out_[static_cast<size_t>(from)];
  for (Edge& e : out)
    if (e.to == to && e.action == action) {
      // Experience outweighs a postulate: a postulated edge the memory also took adds nothing.
      if (postulated && !e.postulated) return;
      e.count += count;
      e.postulated = e.postulated && postulated;
      return;
    }
  out.push_back({to, action, count, postulated});
}

double GraphObserver::Similarity(std::span<const double> a, std::span<const double> b) const {
  double d = 0;
  for (int i = 0; i < dim_; ++i) d += (a[static_cast<size_t>(i)] - b[static_cast<size_t>(i)]) * (a[static_cast<size_t>(i)] - b[static_cast<size_t>(i)]);
  return std::exp(-d);
}

int GraphObserver::Locate(std::span<const double> v, double* confidence, bool* postulated) const {
  // Nearest by squared distance, leaving a cluster as soon as its partial sum
  // passes the best: most clusters are far, so most are left after a pair or two.
  auto nearest = [&](bool experienced, double* best_d) {
    int best = -1;
    double bd = HUGE_VAL;
    const double* x = v.data();
    for (size_t c = 0; c < nodes_.size(); ++c) {
      const ObserverNode& n = nodes_[c];
      if (experienced ? !n.experienced() : n.kind != NodeKind::kPostulated) continue;
      const double* y = codes_.data() + c * static_cast<size_t>(dim_);
      double d = 0;
      for (int i = 0; i < dim_ && d < bd; i += kFeatures) {
        const double a = x[i] - y[i], b = x[i + 1] - y[i + 1], e = x[i + 2] - y[i + 2], f = x[i + 3] - y[i + 3];
        d += a * a + b * b + e * e + f * f;
      }
      if (d < bd) bd = d, best = static_cast<int>(c);
    }
    *best_d = bd;
    return best;
  };
  const double need = -std::log(p_.locate_similarity);
  double d = HUGE_VAL;
  const int e = nearest(true, &d);
  if (confidence) *confidence = std::exp(-d);
  if (postulated) *postulated = false;
  if (e >= 0 && d <= need) return e;
  double dp = HUGE_VAL;
  const int q = nearest(false, &dp);
  if (q >= 0 && dp <= need) {
    if (confidence) *confidence = std::exp(-dp);
    if (postulated) *postulated = true;
    return q;
  }
  return -1;
}

void GraphObserver::Postulate() {
  const int n0 = static_cast<int>(nodes_.size());
  const double spacing = p_.postulate_spacing;
  // A new node unless one is already this near; the node it maps to.
  auto place = [&](std::vector<double> v, Origin origin) {
    double best = 0;
    int at = -1;
    for (size_t c = 0; c < nodes_.size(); ++c) {
      const double s = Similarity(v, code(static_cast<int>(c)));
      if (s > best) best = s, at = static_cast<int>(c);
    }
    if (at >= 0 && best >= spacing) return at;
    return AddNode(std::move(v), NodeKind::kPostulated, origin);
  };
  std::vector<std::vector<Edge>> experienced(out_.begin(), out_.end());
  if (p_.mirror) {
    std::vector<int> image(static_cast<size_t>(n0));
    for (int c = 0; c < n0; ++c) {
      std::vector<double> v(code(c).begin(), code(c).end());
      for (int t = 0; t < len_; ++t) {
        std::swap(v[static_cast<size_t>(t * kFeatures)], v[static_cast<size_t>(t * kFeatures + 1)]);
        v[static_cast<size_t>(t * kFeatures + 3)] = -v[static_cast<size_t>(t * kFeatures + 3)];
      }
      image[static_cast<size_t>(c)] = place(std::move(v), Origin::kMirror);
    }
    for (int a = 0; a < n0; ++a)
      for (const Edge& e : experienced[static_cast<size_t>(a)])
        AddEdge(image[static_cast<size_t>(a)], image[static_cast<size_t>(e.to)], static_cast<int8_t>(-e.action), e.count,
                true);
  }
  // Readings between (or beyond) two situations, with the later one's actions:
  // an action halfway between two is no action a robot takes.
  auto blend = [&](int a, int b, double w) {
    std::vector<double> v(code(b).begin(), code(b).end());
    const auto ca = code(a), cb = code(b);
    for (int t = 0; t < len_; ++t) {
      for (int f = 0; f < 3; ++f) {
        const auto i = static_cast<size_t>(t * kFeatures + f);
        v[i] = std::max(0.0, cb[i] + w * (cb[i] - ca[i]));
      }
      const auto l = static_cast<size_t>(t * kFeatures), r = l + 1;
      const double big = std::max(v[l], v[r]);
      if (big > 0) v[l] /= big, v[r] /= big;  // the coding's louder ear is 1
    }
    return v;
  };
  if (p_.interpolate)
    for (int a = 0; a < n0; ++a)
      for (const Edge& e : experienced[static_cast<size_t>(a)]) {
        if (e.to == a) continue;
        // Landing on a node already there is no new situation: nothing to join.
        const int m = place(blend(a, e.to, -0.5), Origin::kInterpolation);
        if (m < n0) continue;
        AddEdge(a, m, e.action, e.count, true);
        AddEdge(m, e.to, e.action, e.count, true);
      }
  if (p_.extrapolate)
    for (int a = 0; a < n0; ++a)
      for (const Edge& e : experienced[static_cast<size_t>(a)]) {
        const int b = e.to;
        if (b == a) continue;
        // Only where the memory never went on: a trend it did follow is known.
        bool left = false;
        for (const Edge& f : experienced[static_cast<size_t>(b)]) left = left || f.to != b;
        if (left) continue;
        const int x = place(blend(a, b, 1.0), Origin::kExtrapolation);
        if (x < n0) continue;
        // An edge's action begins the situation it leads to: x's first, which it took from b.
        const auto first = static_cast<int8_t>(std::lround(code(x)[3]));
        AddEdge(b, x, first, e.count, true);
      }
}

void GraphObserver::DistancesToGoal() {
  const size_t n = nodes_.size();
  std::vector<std::vector<int>> into(n);
  for (size_t a = 0; a < n; ++a) {
    if (!nodes_[a].located()) continue;
    for (const Edge& e : out_[a])
      if (e.to != static_cast<int>(a) && nodes_[static_cast<size_t>(e.to)].located()) into[static_cast<size_t>(e.to)].push_back(static_cast<int>(a));
  }
  for (auto& node : nodes_) node.to_goal = -1;
  std::vector<int> queue{goal_};
  nodes_[static_cast<size_t>(goal_)].to_goal = 0;
  for (size_t q = 0; q < queue.size(); ++q) {
    const int b = queue[q];
    for (int a : into[static_cast<size_t>(b)]) {
      int& d = nodes_[static_cast<size_t>(a)].to_goal;
      if (d >= 0) continue;
      d = nodes_[static_cast<size_t>(b)].to_goal + 1;
      queue.push_back(a);
    }
  }
}

std::vector<std::pair<int, double>> GraphObserver::Predict(int cluster, int8_t action) const {
  std::vector<std::pair<int, double>> p;
  if (cluster < 0 || static_cast<size_t>(cluster) >= nodes_.size()) return p;
  double total = 0;
  for (const Edge& e : out_[static_cast<size_t>(cluster)])
    if (e.action == action && nodes_[static_cast<size_t>(e.to)].located()) p.emplace_back(e.to, e.count), total += e.count;
  for (auto& [to, share] : p) share /= total;
  return p;
}

bool GraphObserver::LedNearer(int from, int8_t action) const {
  const int here = nodes_[static_cast<size_t>(from)].to_goal;
  for (const Edge& e : out_[static_cast<size_t>(from)]) {
    const int there = nodes_[static_cast<size_t>(e.to)].to_goal;
    if (e.action == action && there >= 0 && (here < 0 || there < here)) return true;
  }
  return false;
}

int GraphObserver::NextHop(int from, int8_t avoid, int8_t* action) const {
  int best = -1, best_d = -1, best_count = 0;
  for (const Edge& e : out_[static_cast<size_t>(from)]) {
    const ObserverNode& to = nodes_[static_cast<size_t>(e.to)];
    if (!to.located() || to.to_goal < 0 || e.to == from || e.action == avoid) continue;
    if (best < 0 || to.to_goal < best_d || (to.to_goal == best_d && e.count > best_count)) {
      best = e.to, best_d = to.to_goal, best_count = e.count;
      *action = e.action;
    }
  }
  return best;
}

int GraphObserver::LocateNext(const memory::SensorActionPair& pair, double* confidence, bool* postulated) const {
  if (seen_ + 1 < static_cast<uint64_t>(len_)) return -1;
  std::vector<double> v(static_cast<size_t>(dim_));
  // The last len_ - 1 pairs heard, oldest first, then this one.
  for (int k = 0; k + 1 < len_; ++k) {
    const uint64_t i = seen_ - static_cast<uint64_t>(len_ - 1) + static_cast<uint64_t>(k);
    std::copy_n(ring_.data() + (i % static_cast<uint64_t>(len_)) * kFeatures, kFeatures, v.data() + static_cast<size_t>(k) * kFeatures);
  }
  double* s = v.data() + static_cast<size_t>(len_ - 1) * kFeatures;
  const double big = std::max(pair.left, pair.right);
  s[0] = big > 0 ? pair.left / big : 0;
  s[1] = big > 0 ? pair.right / big : 0;
  s[2] = learn::CodeIntensity(pair.intensity, peak_, decades_);
  s[3] = pair.action;
  return Locate(v, confidence, postulated);
}

void GraphObserver::Reset() {
  std::fill(ring_.begin(), ring_.end(), 0.0);
  std::fill(located_.begin(), located_.end(), -1);
  seen_ = 0;
  gain_tick_ = escape_start_ = quiet_until_ = 0;
  best_progress_ = escape_from_ = -1;
  best_level_ = level_at_gain_ = 0;
  action_since_ = 0;
  last_action_ = 0;
  fast_level_ = 0;
  std::fill(fast_ring_.begin(), fast_ring_.end(), 0.0);
  now_rate_ = 0;
  now_ = Observation{};
}

const Observation& GraphObserver::Update(const memory::SensorActionPair& pair) {
  // A tick missing (a reading refused) breaks the situation: start it again.
  if (seen_ > 0 && pair.tick != last_tick_ + 1) Reset();
  last_tick_ = pair.tick;
  Observation& o = now_;
  const bool was_escaping = o.escaping;
  const int8_t escape_action = o.escape_action;
  const double level_before = o.level;
  o = Observation{};
  o.tick = pair.tick;
  const double heard = 0.5 * (pair.left + pair.right);
  o.level = seen_ == 0 ? heard : level_before + level_alpha_ * (heard - level_before);
  fast_level_ = seen_ == 0 ? heard : fast_level_ + fast_alpha_ * (heard - fast_level_);
  double& fast_then = fast_ring_[static_cast<size_t>(seen_ % fast_ring_.size())];
  const double fast_before = seen_ >= fast_ring_.size() ? fast_then : HUGE_VAL;
  fast_then = fast_level_;
  o.escaping = was_escaping;
  o.escape_action = escape_action;
  o.surprise_rate = now_rate_;
  const size_t slot = static_cast<size_t>(seen_ % static_cast<uint64_t>(len_));
  const double big = std::max(pair.left, pair.right);
  double* s = ring_.data() + slot * kFeatures;
  s[0] = big > 0 ? pair.left / big : 0;
  s[1] = big > 0 ? pair.right / big : 0;
  s[2] = learn::CodeIntensity(pair.intensity, peak_, decades_);
  s[3] = pair.action;
  ++seen_;
  ++counts_.ticks;
  if (seen_ < static_cast<uint64_t>(len_)) return o;
  o.ready = true;
  // The window ending now, oldest pair first: the oldest sits in the slot after this one.
  for (int k = 0; k < len_; ++k) {
    const size_t from = ((slot + 1 + static_cast<size_t>(k)) % static_cast<size_t>(len_)) * kFeatures;
    std::copy_n(ring_.data() + from, kFeatures, window_.data() + static_cast<size_t>(k) * kFeatures);
  }
  o.cluster = Locate(window_, &o.confidence, &o.postulated);
  if (o.cluster < 0) ++counts_.unknown;
  else ++nodes_[static_cast<size_t>(o.cluster)].visits;
  // The prediction made a situation ago, from where the robot was then and
  // the action that began the situation since (this window's first).
  const size_t back = static_cast<size_t>(seen_ % static_cast<uint64_t>(len_));  // the slot written len_ ticks ago
  const int then = seen_ > static_cast<uint64_t>(len_) ? located_[back] : -1;
  located_[back] = o.cluster;
  bool event = false;
  if (then >= 0) {
    const auto lead = static_cast<int8_t>(window_[3]);
    bool any = false;
    double best = 0;
    // Postulated edges count too: left out, the surprise rate rose on runs
    // without a fault (5 and 3 false alarms over 10 held-out runs each at the
    // threshold calibrated on others, against none with them).
    for (const Edge& e : out_[static_cast<size_t>(then)]) {
      if (e.action != lead || !nodes_[static_cast<size_t>(e.to)].located()) continue;
      any = true;
      best = std::max(best, Similarity(window_, code(e.to)));
    }
    if (any) {
      event = o.checked = true;
      o.departed = o.cluster < 0 || best < p_.predict_similarity;
      ObserverNode& was = nodes_[static_cast<size_t>(then)];
      if (was.kind == NodeKind::kPostulated) {
        // Met: one checked prediction decides.
        if (o.departed) {
          was.kind = NodeKind::kDiscarded;
          ++counts_.discarded;
          DistancesToGoal();
        } else {
          was.kind = NodeKind::kConfirmed;
          ++counts_.confirmed;
        }
      }
    } else {
      ++counts_.unpredicted;
    }
  }
  // Nothing remembered is near: the world is not as remembered, predicted or not.
  if (o.cluster < 0) event = o.departed = true;
  if (event) {
    if (o.checked) ++counts_.checked;
    if (o.departed && o.checked) ++counts_.departed;  // unknown ticks are counted apart, in `unknown`
    now_rate_ += alpha_ * ((o.departed ? 1.0 : 0.0) - now_rate_);
  }
  o.surprise_rate = now_rate_;
  o.surprised = now_rate_ > p_.surprise_threshold;
  o.progress = o.cluster >= 0 ? nodes_[static_cast<size_t>(o.cluster)].to_goal : -1;

  // Progress: nearer the goal than the worst since the last gain, or the
  // level up on the lowest since then by level_gain.
  const bool gained = o.progress == 0 || (o.progress > 0 && best_progress_ >= 0 && o.progress < best_progress_) ||
                      o.level > best_level_ * (1 + p_.level_gain);
  if (gained || seen_ == static_cast<uint64_t>(len_)) {
    gain_tick_ = seen_;
    best_progress_ = o.progress;
    best_level_ = level_at_gain_ = o.level;
  } else {
    if (o.progress > best_progress_) best_progress_ = o.progress;
    best_level_ = std::min(best_level_, o.level);
  }
  if (seen_ == static_cast<uint64_t>(len_) || pair.action != last_action_) action_since_ = seen_;
  last_action_ = pair.action;
  if (o.escaping) {
    // Back on a gaining path: nearer the goal than where it stuck, or louder.
    if ((o.progress >= 0 && o.progress < escape_from_) || fast_level_ > fast_before * (1 + p_.level_gain)) {
      o.escaping = false;
      ++counts_.escapes_gained;
      gain_tick_ = seen_;
      best_progress_ = o.progress;
      best_level_ = level_at_gain_ = o.level;
    } else if (seen_ - escape_start_ >= escape_ticks_) {
      o.escaping = false;
      ++counts_.escapes_timed_out;
      quiet_until_ = seen_ + stuck_ticks_;
      gain_tick_ = seen_;
      level_at_gain_ = o.level;
    } else if (o.cluster >= 0) {
      int8_t a = o.escape_action;
      if (NextHop(o.cluster, avoid_, &a) >= 0) o.escape_action = a;
    }
  } else if (seen_ >= quiet_until_ && seen_ - gain_tick_ >= stuck_ticks_ && o.progress > 0) {
    // A trap: the level has fallen since the last gain (a level merely held
    // is a robot keeping its place), and the memory never went nearer this
    // way from here, or the robot has done nothing else all this while (a
    // situation the memory cannot tell from a gaining one, as a leader behind
    // from one ahead).
    const bool falling = o.level < level_at_gain_ * (1 - p_.level_gain);
    const bool never = !LedNearer(o.cluster, pair.action);
    const bool persisting = seen_ - action_since_ >= stuck_ticks_;
    if (falling && (never || persisting)) {
      o.stuck = true;
      ++counts_.stuck;
      int8_t a = 0;
      if (p_.escape && NextHop(o.cluster, pair.action, &a) >= 0) {
        o.escaping = true;
        o.escape_action = a;
        avoid_ = pair.action;
        escape_start_ = seen_;
        escape_from_ = o.progress;
      } else {
        gain_tick_ = seen_;  // reported; watch a whole stuck_s again before the next
        level_at_gain_ = o.level;
      }
    }
  }
  return o;
}

size_t GraphObserver::experienced() const {
  return static_cast<size_t>(std::count_if(nodes_.begin(), nodes_.end(), [](const ObserverNode& n) { return n.experienced(); }));
}

size_t GraphObserver::postulated() const {
  return static_cast<size_t>(
      std::count_if(nodes_.begin(), nodes_.end(), [](const ObserverNode& n) { return n.kind == NodeKind::kPostulated; }));
}

std::string GraphObserver::Json() const {
  std::string s = "{\n \"situation_length\": " + std::to_string(len_) + ",\n \"goal\": " + std::to_string(goal_) +
                  ",\n \"nodes\": [\n";
  char buf[320];
  for (size_t c = 0; c < nodes_.size(); ++c) {
    const ObserverNode& n = nodes_[c];
    std::snprintf(buf, sizeof buf,
                  "  {\"id\": %zu, \"kind\": \"%s\", \"origin\": \"%s\", \"left\": %.6g, \"right\": %.6g, "
                  "\"intensity\": %.6g, \"action\": %d, \"to_goal\": %d, \"goal\": %s, \"visits\": %llu}%s\n",
                  c, NodeKindName(n.kind), OriginName(n.origin), n.left, n.right, n.intensity, n.action, n.to_goal,
                  n.goal ? "true" : "false", static_cast<unsigned long long>(n.visits), c + 1 < nodes_.size() ? "," : "");
    s += buf;
  }
  s += " ],\n \"edges\": [\n";
  bool first = true;
  for (size_t a = 0; a < out_.size(); ++a)
    for (const Edge& e : out_[a]) {
      std::snprintf(buf, sizeof buf, "%s  {\"from\": %zu, \"to\": %d, \"action\": %d, \"count\": %d, \"postulated\": %s}",
                    first ? "" : ",\n", a, e.to, e.action, e.count, e.postulated ? "true" : "false");
      s += buf;
      first = false;
    }
  s += "\n ]\n}\n";
  return s;
}

}  // namespace shoal::observer
