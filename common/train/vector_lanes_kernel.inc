// The vector-lane kernel, included by vector_lanes.cc once per instruction
// set inside its own namespace, with SHOAL_LANES_W (lanes per vector) defined
// and under that set's `#pragma GCC target`: the same source compiles to
// SSE2, AVX2 or AVX-512 code. Every operation mirrors a scalar one of
// sim::body, nn::Network's unrolled pass or shoal::SinCos, in its order.

constexpr int W = SHOAL_LANES_W;
using V = double __attribute__((vector_size(8 * W)));
using M = int64_t __attribute__((vector_size(8 * W)));

[[gnu::always_inline]] inline V Splat(double x) {
  V v = {};
  for (int l = 0; l < W; ++l) v[l] = x;
  return v;
}
[[gnu::always_inline]] inline M SplatM(int64_t x) {
  M v = {};
  for (int l = 0; l < W; ++l) v[l] = x;
  return v;
}
// Whether any lane's mask is set (all ones); a step asks several times.
[[gnu::always_inline]] inline bool Any(M m) {
#if defined(__x86_64__) && SHOAL_LANES_W == 8
  return _mm512_test_epi64_mask(reinterpret_cast<__m512i>(m), reinterpret_cast<__m512i>(m)) != 0;
#elif defined(__x86_64__) && SHOAL_LANES_W == 4
  return _mm256_movemask_pd(reinterpret_cast<__m256d>(m)) != 0;
#elif defined(__x86_64__) && SHOAL_LANES_W == 2
  return _mm_movemask_pd(reinterpret_cast<__m128d>(m)) != 0;
#else
  int64_t a = 0;
  for (int l = 0; l < W; ++l) a |= m[l];
  return a != 0;
#endif
}
// std::max and std::min's results, NaN and signed zeros included.
[[gnu::always_inline]] inline V Max(V a, V b) { return a < b ? b : a; }
[[gnu::always_inline]] inline V Min(V a, V b) { return b < a ? b : a; }
[[gnu::always_inline]] inline V Clamp(V v, V lo, V hi) { return Min(Max(v, lo), hi); }

[[gnu::always_inline]] inline V Sqrt(V v) {
#if defined(__x86_64__) && SHOAL_LANES_W == 8
  return _mm512_maskz_sqrt_pd(static_cast<__mmask8>(0xFF), v);  // no undefined source (a false GCC 12 warning)
#elif defined(__x86_64__) && SHOAL_LANES_W == 4
  return _mm256_sqrt_pd(v);
#elif defined(__x86_64__) && SHOAL_LANES_W == 2
  return _mm_sqrt_pd(v);
#else
  for (int l = 0; l < W; ++l) v[l] = std::sqrt(v[l]);
  return v;
#endif
}

// sim::WrapAngle: its two one-turn cases in vector form, anything farther
// (never seen while stepping) lane by lane.
[[gnu::always_inline]] inline V Wrap(V a) {
  const V pi = Splat(M_PI), three_pi = Splat(3 * M_PI), two_pi = Splat(2.0 * M_PI);
  const M up = (a > pi) & (a <= three_pi);
  const M down = (a <= -pi) & (a > -three_pi);
  V r = up ? a - two_pi : (down ? a + two_pi : a);
  const M far = ~((a > -three_pi) & (a <= three_pi));
  if (Any(far))
    for (int l = 0; l < W; ++l)
      if (far[l]) r[l] = sim::WrapAngle(a[l]);
  return r;
}

// shoal::SinCos, operation for operation (see common/base/arith.h); the
// quadrant comes from the rounding sum's low bits instead of a conversion.
[[gnu::always_inline]] inline void SinCos(V x, V& sin_x, V& cos_x) {
  const V round = Splat(6755399441055744.0);
  const V t0 = x * Splat(0.6366197723675814) + round;
  const V k = t0 - round;
  const M q = reinterpret_cast<M>(t0) - reinterpret_cast<M>(round);
  const V hi = Splat(1.5707963267341256), mid = Splat(6.077100506303966e-11), lo_c = Splat(2.0222662487959506e-21);
  const V u = x - k * hi, v = k * mid;
  const V t = u - v;
  const V r = t - k * lo_c;
  const V lo = ((u - t) - v) + ((t - r) - k * lo_c);
  const V z = r * r;
  const V z2 = z * z, z4 = z2 * z2;
  const V ps = (Splat(-0.16666666666666666) + Splat(0.008333333333330948) * z) +
               (Splat(-0.00019841269836758574) + Splat(2.755731610255244e-06) * z) * z2 +
               (Splat(-2.5051131845003624e-08) + Splat(1.5918129294866608e-10) * z) * z4;
  const V pc = (Splat(0.041666666666666664) + Splat(-0.0013888888888887398) * z) +
               (Splat(2.480158729876569e-05) + Splat(-2.7557317271729793e-07) * z) * z2 +
               (Splat(2.08761462684032e-09) + Splat(-1.1382632425521717e-11) * z) * z4;
  const V s = r + (lo + (r * z) * ps);
  const V hz = Splat(0.5) * z, w = Splat(1.0) - hz;
  const V c = w + (((Splat(1.0) - w) - hz) + (z2 * pc - r * lo));
  const M zero = SplatM(0);
  const M odd = (q & 1) != zero;
  const V a = odd ? c : s, b = odd ? s : c;
  sin_x = (q & 2) != zero ? -a : a;
  cos_x = ((q + 1) & 2) != zero ? -b : b;
}

// e^x for the sigmoid: x = k ln2 + r with |r| <= ln2/2 (ln2 in two parts, the
// first with k ln2 exact), e^r by its Taylor series to r^13 (truncation under
// 5e-18), scaled by 2^k built in the exponent bits. x is held to
// [-708, 709], where 2^k stays a normal number: above, the sigmoid is 1 to
// the last bit; below -709 it gives about 1.2e-308 where libm's gives less
// or 0 (a sigmoid network is not bit for bit with the scalar lanes anyway).
[[gnu::always_inline]] inline V Exp(V x) {
  x = Clamp(x, Splat(-708.0), Splat(709.0));
  const V round = Splat(6755399441055744.0);
  const V t0 = x * Splat(1.4426950408889634) + round;
  const V k = t0 - round;
  const M ki = reinterpret_cast<M>(t0) - reinterpret_cast<M>(round);
  const V r = (x - k * Splat(6.93147180369123816490e-01)) - k * Splat(1.90821492927058770002e-10);
  const V r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const V p01 = Splat(1.0) + r;
  const V p23 = Splat(1.0 / 2) + Splat(1.0 / 6) * r;
  const V p45 = Splat(1.0 / 24) + Splat(1.0 / 120) * r;
  const V p67 = Splat(1.0 / 720) + Splat(1.0 / 5040) * r;
  const V p89 = Splat(1.0 / 40320) + Splat(1.0 / 362880) * r;
  const V p1011 = Splat(1.0 / 3628800) + Splat(1.0 / 39916800) * r;
  const V p1213 = Splat(1.0 / 479001600) + Splat(1.0 / 6227020800) * r;
  const V q0 = p01 + p23 * r2, q1 = p45 + p67 * r2, q2 = p89 + p1011 * r2;
  const V e = (q0 + q1 * r4) + (q2 + p1213 * r4) * r8;
  const M scale = (ki + SplatM(1023)) << 52;
  return e * reinterpret_cast<V>(scale);
}

// One robot's state per lane (sim::RobotState with its heading's cos/sin).
struct Bodies {
  V x = {}, y = {}, heading = {}, speed = {}, cos_h = {}, sin_h = {};

  void Set(int l, const sim::RobotState& s) {
    sim::RobotState placed = s;
    double c = 1, sn = 0;
    sim::body::Place(placed, c, sn);
    x[l] = placed.pos.x;
    y[l] = placed.pos.y;
    heading[l] = placed.heading;
    speed[l] = placed.speed;
    cos_h[l] = c;
    sin_h[l] = sn;
  }
  // sim::body::Move with inline turns.
  [[gnu::always_inline]] void Move(V turn, V want_speed, V max_turn, V top_speed, V dt) {
    const V t = Clamp(turn, -max_turn, max_turn);
    speed = Clamp(want_speed, Splat(0.0), top_speed);
    const M turning = t != Splat(0.0);
    const V h = Wrap(heading + t);
    V sn, c;
    SinCos(h, sn, c);
    heading = turning ? h : heading;
    sin_h = turning ? sn : sin_h;
    cos_h = turning ? c : cos_h;
    x += speed * dt * cos_h;
    y += speed * dt * sin_h;
  }
};

// The settings every lane shares, as vectors.
struct Constants {
  V max_turn, top_speed, dt, ambient, speed_gain, offset, cos_ear, sin_ear, left_gain, right_gain, near2;
  V in_min, in_max, out_min, out_max, out_span, body_turn, body_speed;

  Constants(const sim::SimParams& sp, const nn::NetworkShape& shape) {
    const control::BodyLimits body = control::BodyLimits::From(sp);
    max_turn = Splat(sp.max_turn_per_step());
    top_speed = Splat(sp.top_speed);
    dt = Splat(sp.dt);
    ambient = Splat(sp.ambient_volume);
    speed_gain = Splat(sp.speed_volume_gain);
    offset = Splat(sp.sensor_offset);
    cos_ear = Splat(std::cos(sp.sensor_angle));
    sin_ear = Splat(std::sin(sp.sensor_angle));
    left_gain = Splat(sp.left_gain);
    right_gain = Splat(sp.right_gain);
    near2 = Splat(sp.near_field * sp.near_field);
    in_min = Splat(shape.input_min);
    in_max = Splat(shape.input_max);
    out_min = Splat(shape.output_min);
    out_max = Splat(shape.output_max);
    out_span = Splat(shape.output_max - shape.output_min);
    body_turn = Splat(body.max_turn_per_step);
    body_speed = Splat(body.top_speed);
  }
};

// One vector of lanes: a test each, with its network's weights and
// transfer choices lane by lane (weight q of lane l at w[q][l]).
struct Group {
  V w[kMaxVectorWeights];
  M discrete[kMaxVectorHidden], sigmoid[kMaxVectorHidden];
  Bodies leader, me;
  V leg_heading = {}, leg_speed = {}, sum = {};
  // No initialiser calls a kernel function: the implicit constructor is not
  // compiled for the kernel's instruction set. take_next sets every lane of
  // these, and of the weights and masks.
  M leg_steps = {}, k = {}, steps = {}, active = {};
  size_t net_of[W] = {};
  int tests_done[W] = {};
  double total[W] = {};
  // This step's intermediate results, phase to phase.
  V leader_turn = {}, heard_left = {}, heard_right = {}, turn = {}, speed = {};
};

// Runs a batch's tests on G groups of W lanes. The groups are stepped phase
// by phase in turn, not one after the other: a step is one long chain of
// dependent operations (ears, network, turn, position), so one vector alone
// keeps the core waiting; G independent chains fill it. NI, NH: the shape
// fixed at compile time (the GA's usual ones, whose loops then unroll), or
// 0: read from the networks.
template <int NI, int NH>
void RunShape(const LaneJob& job) {
  constexpr int G = SHOAL_LANES_G;
  const TaskParams& p = *job.p;
  const sim::SimParams& sp = p.sim;
  const nn::NetworkShape& shape = job.nets.front()->shape();
  const int ni = NI > 0 ? NI : shape.inputs, nh = NH > 0 ? NH : shape.hidden;
  const int weights = shape.weight_count();
  const size_t n = job.nets.size();
  const bool noisy = sp.sensor_noise > 0;
  const Constants c(sp, shape);
  const V one = Splat(1.0), zero = Splat(0.0);
  const bool band = p.keep_distance > 0;
  const V c_keep = Splat(p.keep_distance), c_weight = Splat(p.too_close_weight);
  // On the stack: std::allocator does not align a heap array of these.
  Group groups[G];
  size_t next = 0;

  auto start_test = [&](Group& g, int l) {
    const TestStart t = DrawStart(p, job.rngs[g.net_of[l]]);
    g.leader.Set(l, t.leader);
    g.me.Set(l, t.follower);
    g.leg_steps[l] = 0;  // a new autopilot: its first step draws a leg
    g.leg_heading[l] = g.leg_speed[l] = 0;
    g.k[l] = 0;
    g.steps[l] = t.steps;
    g.sum[l] = 0;
  };
  // Lane l takes the next network, or falls idle: an idle lane keeps
  // stepping its last state (finite, never drawing) until all are done.
  auto take_next = [&](Group& g, int l) {
    if (next == n) {
      g.active[l] = 0;
      g.leg_steps[l] = g.steps[l] = 1 << 30;
      // A lane that never had a network steps a network of zeros (finite).
      for (int q = 0; q < weights; ++q) g.w[q][l] = 0;
      for (int j = 0; j < nh; ++j) g.discrete[j][l] = g.sigmoid[j][l] = 0;
      return;
    }
    const size_t i = next++;
    const nn::Network& net = *job.nets[i];
    g.net_of[l] = i;
    g.active[l] = -1;
    g.tests_done[l] = 0;
    g.total[l] = 0;
    for (int q = 0; q < weights; ++q) g.w[q][l] = net.weights()[static_cast<size_t>(q)];
    for (int j = 0; j < nh; ++j) {
      g.discrete[j][l] = net.transfer()[j] == nn::TransferFunction::kDiscrete ? -1 : 0;
      g.sigmoid[j][l] = net.transfer()[j] == nn::TransferFunction::kSigmoid ? -1 : 0;
    }
    start_test(g, l);
  };
  for (Group& g : groups)
    for (int l = 0; l < W; ++l) take_next(g, l);

  // The groups with a live lane: once the batch runs out, an idle group
  // costs nothing.
  Group* live[G];
  int lives = 0;
  auto find_live = [&] {
    lives = 0;
    for (Group& g : groups)
      if (Any(g.active)) live[lives++] = &g;
    return lives > 0;
  };
  while (find_live()) {
    const std::span<Group*> stepping(live, static_cast<size_t>(lives));
    // The leader's autopilot (sim::RandomAutopilot::Next).
    for (Group* gp : stepping) {
      Group& g = *gp;
      if (Any((g.leg_steps <= SplatM(0)) & g.active))
        for (int l = 0; l < W; ++l) {
          if (!g.active[l] || g.leg_steps[l] > 0) continue;
          const auto leg = sim::RandomAutopilot::DrawLeg(p.leader, g.leader.heading[l], sp, job.rngs[g.net_of[l]]);
          g.leg_heading[l] = leg.heading;
          g.leg_speed[l] = leg.speed;
          g.leg_steps[l] = leg.steps;
        }
      g.leg_steps -= SplatM(1);
      g.leader_turn = Clamp(Wrap(g.leg_heading - g.leader.heading), -c.max_turn, c.max_turn);
    }
    // What the follower's ears hear of the leader (sim::body::Intensity).
    for (Group* gp : stepping) {
      Group& g = *gp;
      const Bodies& me = g.me;
      const V vol = c.ambient + c.speed_gain * g.leader.speed;
      const V lex = me.x + c.offset * (me.cos_h * c.cos_ear - me.sin_h * c.sin_ear);
      const V ley = me.y + c.offset * (me.sin_h * c.cos_ear + me.cos_h * c.sin_ear);
      const V rex = me.x + c.offset * (me.cos_h * c.cos_ear + me.sin_h * c.sin_ear);
      const V rey = me.y + c.offset * (me.sin_h * c.cos_ear - me.cos_h * c.sin_ear);
      const V ldx = lex - g.leader.x, ldy = ley - g.leader.y, rdx = rex - g.leader.x, rdy = rey - g.leader.y;
      g.heard_left = c.left_gain * vol / Max(ldx * ldx + ldy * ldy, c.near2);
      g.heard_right = c.right_gain * vol / Max(rdx * rdx + rdy * rdy, c.near2);
    }
    if (noisy)
      for (Group* gp : stepping)
        for (int l = 0; l < W; ++l) {
          Group& g = *gp;
          if (!g.active[l]) continue;
          sim::SensorReading r{g.heard_left[l], g.heard_right[l]};
          sim::body::AddNoise(r, sp, job.rngs[g.net_of[l]]);
          g.heard_left[l] = r.left;
          g.heard_right[l] = r.right;
        }
    // The network (nn::Network's pass: clamp, hidden sums from 0 in index
    // order, transfer, output sums, clamp), then
    // control::NetworkController::ContinuousAction.
    for (Group* gp : stepping) {
      Group& g = *gp;
      V x[3], hidden[kMaxVectorHidden];
      x[0] = g.heard_left;
      x[1] = g.heard_right;
      if (ni == 3) x[2] = Splat(0.5) * (g.heard_left + g.heard_right);
      for (int i = 0; i < ni; ++i) x[i] = Clamp(x[i], c.in_min, c.in_max);
      for (int j = 0; j < nh; ++j) {
        V a = {};
        for (int i = 0; i < ni; ++i) a += g.w[j * ni + i] * x[i];
        const V step = a > zero ? one : -one;
        const V logistic = one / (one + Exp(-a));
        hidden[j] = g.discrete[j] ? step : (g.sigmoid[j] ? logistic : a);
      }
      V y[2];
      const V* w2 = g.w + ni * nh;
      for (int o = 0; o < 2; ++o) {
        V a = {};
        for (int j = 0; j < nh; ++j) a += w2[o * nh + j] * hidden[j];
        y[o] = Clamp(a, c.out_min, c.out_max);
      }
      g.turn = Clamp(y[0], -one, one) * c.body_turn;
      g.speed = (y[1] - c.out_min) / c.out_span * c.body_speed;
    }
    for (Group* gp : stepping) {
      Group& g = *gp;
      g.leader.Move(g.leader_turn, g.leg_speed, c.max_turn, c.top_speed, c.dt);
      g.me.Move(g.turn, g.speed, c.max_turn, c.top_speed, c.dt);
      const V dx = g.leader.x - g.me.x, dy = g.leader.y - g.me.y;
      const V d = Sqrt(dx * dx + dy * dy);
      g.sum += band ? d + c_weight * Max(zero, c_keep - d) : d;
      g.k += SplatM(1);
    }
    for (Group* gp : stepping) {
      Group& g = *gp;
      if (!Any((g.k >= g.steps) & g.active)) continue;
      for (int l = 0; l < W; ++l) {
        if (!g.active[l] || g.k[l] < g.steps[l]) continue;
        g.total[l] += g.sum[l] / static_cast<int>(g.steps[l]);
        if (++g.tests_done[l] < p.tests) {
          start_test(g, l);
        } else {
          job.scores[g.net_of[l]] = g.total[l] / p.tests;
          take_next(g, l);
        }
      }
    }
  }
}

void Run(const LaneJob& job) {
  const nn::NetworkShape& s = job.nets.front()->shape();
  if (s.inputs == 2 && s.hidden == 4) return RunShape<2, 4>(job);
  if (s.inputs == 3 && s.hidden == 4) return RunShape<3, 4>(job);
  RunShape<0, 0>(job);
}
