// shoal-netdelay: a delayer for fault runs, since this kernel has no netem
// qdisc. Packets that an iptables rule sends to NFQUEUE queue N are held and
// released (accepted) after delay ± jitter, drawn uniformly from a seeded
// generator; with jitter they can overtake each other, as on a real network.
//   ip netns exec NS iptables -A OUTPUT -p udp -j NFQUEUE --queue-num 5
//   ip netns exec NS shoal-netdelay --queue 5 --delay-ms 50 --jitter-ms 20
// On SIGINT/SIGTERM it releases what it holds and prints what it did.
#include <arpa/inet.h>
#include <linux/netfilter.h>
#include <libnetfilter_queue/libnetfilter_queue.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <time.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <queue>
#include <vector>

#include "common/base/rng.h"

namespace {

volatile sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

int64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct Held {
  int64_t due;
  uint32_t id;
  bool operator>(const Held& o) const { return due > o.due; }
};

struct Delayer {
  shoal::Rng rng;
  double delay_ns, jitter_ns;
  std::priority_queue<Held, std::vector<Held>, std::greater<>> held;
  uint64_t packets = 0;
  double total_delay_ns = 0;
};

int OnPacket(nfq_q_handle*, nfgenmsg*, nfq_data* nfa, void* data) {
  auto* d = static_cast<Delayer*>(data);
  const nfqnl_msg_packet_hdr* ph = nfq_get_msg_packet_hdr(nfa);
  if (ph == nullptr) return 0;
  const double wait = std::max(0.0, d->delay_ns + d->rng.Uniform(-d->jitter_ns, d->jitter_ns));
  d->held.push({NowNs() + static_cast<int64_t>(wait), ntohl(ph->packet_id)});
  ++d->packets;
  d->total_delay_ns += wait;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Hold packets queued by an iptables NFQUEUE rule for a delay ± jitter, then let them go",
               "shoal-netdelay");
  int queue = 0;
  double delay_ms = 50, jitter_ms = 0;
  uint64_t seed = 1;
  app.add_option("--queue", queue, "NFQUEUE queue number")->required()->check(CLI::Range(0, 65535));
  app.add_option("--delay-ms", delay_ms, "Mean delay")->capture_default_str()->check(CLI::Range(0.0, 60000.0));
  app.add_option("--jitter-ms", jitter_ms, "Uniform jitter, ± this")->capture_default_str()->check(CLI::Range(0.0, 60000.0));
  app.add_option("--seed", seed, "The jitter's random seed")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "shoal-netdelay: error: %s (see shoal-netdelay --help)\n", e.what());
    return 2;
  }
  Delayer d{shoal::Rng(seed), delay_ms * 1e6, jitter_ms * 1e6, {}, 0, 0};
  nfq_handle* h = nfq_open();
  if (h == nullptr) {
    std::fprintf(stderr, "shoal-netdelay: error: cannot open netfilter queue handling (needs root: %s)\n", std::strerror(errno));
    return 2;
  }
  nfq_unbind_pf(h, AF_INET);  // an old kernel's binding; failing is fine
  if (nfq_bind_pf(h, AF_INET) < 0) {
    std::fprintf(stderr, "shoal-netdelay: error: cannot bind to IPv4 packets: %s\n", std::strerror(errno));
    return 2;
  }
  nfq_q_handle* qh = nfq_create_queue(h, static_cast<uint16_t>(queue), &OnPacket, &d);
  if (qh == nullptr) {
    std::fprintf(stderr, "shoal-netdelay: error: --queue %d: cannot take the queue (another process holds it?)\n", queue);
    return 2;
  }
  nfq_set_mode(qh, NFQNL_COPY_META, 0);
  nfq_set_queue_maxlen(qh, 65536);
  // Past the queue's length the kernel lets packets through rather than
  // dropping them: this tool delays, it must not add loss of its own.
  nfq_set_queue_flags(qh, NFQA_CFG_F_FAIL_OPEN, NFQA_CFG_F_FAIL_OPEN);
  signal(SIGINT, OnSignal);
  signal(SIGTERM, OnSignal);
  const int fd = nfq_fd(h);
  // A burst larger than the socket's buffer would lose queue messages, and
  // their packets would never get a verdict: a big buffer, and no ENOBUFS
  // error (a lost message's packet is then failed open by the kernel).
  const int rcvbuf = 8 << 20, one = 1;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof rcvbuf);
  setsockopt(fd, SOL_NETLINK, NETLINK_NO_ENOBUFS, &one, sizeof one);
  std::vector<char> buf(1 << 16);
  std::fprintf(stderr, "shoal-netdelay: queue %d, delay %g ms ± %g ms\n", queue, delay_ms, jitter_ms);
  while (!g_stop) {
    const int64_t now = NowNs();
    while (!d.held.empty() && d.held.top().due <= now) {
      nfq_set_verdict(qh, d.held.top().id, NF_ACCEPT, 0, nullptr);
      d.held.pop();
    }
    const int timeout_ms =
        d.held.empty() ? 100 : static_cast<int>(std::clamp<int64_t>((d.held.top().due - now + 999'999) / 1'000'000, 0, 100));
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) > 0 && (p.revents & POLLIN)) {
      for (int k = 0; k < 64; ++k) {  // what arrived meanwhile, without starving the releases
        const ssize_t n = recv(fd, buf.data(), buf.size(), MSG_DONTWAIT);
        if (n <= 0) break;
        nfq_handle_packet(h, buf.data(), static_cast<int>(n));
      }
    }
  }
  while (!d.held.empty()) {
    nfq_set_verdict(qh, d.held.top().id, NF_ACCEPT, 0, nullptr);
    d.held.pop();
  }
  nfq_destroy_queue(qh);
  nfq_close(h);
  std::printf("shoal-netdelay: %llu packets delayed, mean %.1f ms\n", static_cast<unsigned long long>(d.packets),
              d.packets ? d.total_delay_ns / static_cast<double>(d.packets) / 1e6 : 0.0);
  return 0;
}
