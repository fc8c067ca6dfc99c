// The hardware path without sound hardware (ALSA file-backed PCMs):
// a follower's stereo audio is rendered to a raw file, shoal-audio captures
// it through a file-backed PCM and publishes readings over real DDS; this
// test (a separate participant) and an unchanged shoal-robot process receive
// them, and each is checked against the listener run in-process on the same
// samples — the robot's by the recent memory it saves on exit. The
// chirp it plays goes to a file-backed playback PCM and must be the chirp,
// byte for byte. Only the device names differ from a robot with a sound card.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <thread>

#include "common/acoustics/chirp.h"
#include "common/acoustics/listener.h"
#include "common/acoustics/render.h"
#include "common/base/rng.h"
#include "common/memory/memory_file.h"
#include "common/security/keystore.h"
#include "common/transport/topics.h"
#include "common/transport/transport.h"

namespace shoal {
namespace {

namespace fs = std::filesystem;

struct Spawned {
  pid_t pid = -1;
  Spawned() = default;
  Spawned(const Spawned&) = delete;
  Spawned(Spawned&& o) noexcept : pid(o.pid) { o.pid = -1; }
  // A failed assertion returns before the processes are stopped: a console
  // left running kept ctest waiting on its output for the test's whole
  // timeout (600 s). A child not yet reaped is killed here.
  ~Spawned() {
    if (pid > 0 && waitpid(pid, nullptr, WNOHANG) == 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
  int Wait() {
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  }
};

Spawned Spawn(const std::vector<std::string>& args, const std::string& alsa_config, const std::string& log) {
  Spawned s;
  s.pid = fork();
  if (s.pid == 0) {
    setenv("ALSA_CONFIG_PATH", alsa_config.c_str(), 1);
    FILE* f = std::freopen(log.c_str(), "w", stderr);
    (void)f;
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return s;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Takes what `reader` hears until process `pid` exits (and a moment after,
// for the last samples in flight); returns its exit status.
int TakeUntilExit(pid_t pid, transport::Reader<msg::SensorReading>& reader, std::vector<msg::SensorReading>* got) {
  int status = -1;
  for (;;) {
    reader.Take(*got);
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) {
      status = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  reader.Take(*got);
  return status;
}

class AudioPath : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("shoal-audio-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    alsa_ = (dir_ / "asound.conf").string();
    std::ofstream(alsa_) << "pcm.shoal_in { type file slave.pcm \"null\" file \"/dev/null\" infile \"" << (dir_ / "in.raw").string()
                         << "\" format \"raw\" }\n"
                         << "pcm.shoal_out { type file slave.pcm \"null\" file \"" << (dir_ / "out.raw").string()
                         << "\" format \"raw\" }\n";
    alsa_path_ = "/usr/share/alsa/alsa.conf:" + alsa_;
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string alsa_, alsa_path_;
};

// With `keystore`, every process (and this test, as the observer) runs under
// DDS-Security, each with its own enclave: shoal-audio as `audio`.
void ReadingsOverDds(const fs::path& dir, const std::string& alsa_path, const std::string& keystore, int domain) {
  // 6 s of what a follower 2 m behind and a little left of its leader hears.
  const double fs_hz = 11025, seconds = 6;
  acoustics::ChirpParams lead;
  lead.f_start = 300;
  lead.f_end = 500;
  const acoustics::ChirpSource leader(lead);
  const auto n = static_cast<size_t>(seconds * fs_hz);
  std::vector<float> l(n), r(n);
  leader.Render(0, l, 0.05f);
  leader.Render(0, r, 0.03f);
  Rng noise(3);
  std::vector<int16_t> pcm(2 * n);
  for (size_t i = 0; i < n; ++i) {
    pcm[2 * i] = acoustics::ToPcm16(l[i] + static_cast<float>(1e-3 * noise.Normal()));
    pcm[2 * i + 1] = acoustics::ToPcm16(r[i] + static_cast<float>(1e-3 * noise.Normal()));
  }
  std::ofstream((dir / "in.raw").string(), std::ios::binary)
      .write(reinterpret_cast<const char*>(pcm.data()), static_cast<std::streamsize>(pcm.size() * 2));
  // What the listener makes of exactly those samples.
  std::map<uint64_t, std::pair<double, double>> expected;
  {
    acoustics::Listener listener({}, {{300, 500}});
    const double ref = acoustics::ReferencePower(lead, 0.1);
    std::vector<float> a(n), b(n);
    for (size_t i = 0; i < n; ++i) a[i] = pcm[2 * i] / 32768.0f, b[i] = pcm[2 * i + 1] / 32768.0f;
    listener.Push(a, b, [&](const acoustics::ListenerUpdate& u) {
      if (u.valid) expected[u.index] = {u.bands[0].left / ref, u.bands[0].right / ref};
    });
  }
  ASSERT_GE(expected.size(), 15u);

  transport::ParticipantOptions po{transport::Backend::kFastDds, domain, "audio-test"};
  std::vector<std::string> secure;
  if (!keystore.empty()) {
    po.security = security::LoadEnclave(keystore, "observer", std::time(nullptr));
    secure = {"--security", keystore};
  }
  auto dds = transport::Participant::Create(po);
  auto reader = dds->CreateReader(transport::topics::kSensor);
  // A robot process, unchanged, assigned by the console; it records what it hears.
  const std::string bin = SHOAL_BINARY_DIR;
  // Four robots: the console publishes Table 4.3's bands, robot 1 chirps in
  // 1200-1400 Hz and listens for robot 0's 300-500 Hz.
  std::ofstream((dir / "scenario.txtpb").string()) << "formation {\n  robots: 4\n}\n";
  auto with = [&](std::vector<std::string> args) {
    args.insert(args.end(), secure.begin(), secure.end());
    return args;
  };
  Spawned console = Spawn(with({bin + "/shoal-console", "--autopilot", "--scenario", (dir / "scenario.txtpb").string(),
                                "--quiet", "--dds", "fastdds", "--domain", std::to_string(domain)}),
                          alsa_path, (dir / "console.log").string());
  Spawned robot = Spawn(with({bin + "/shoal-robot", "--id", "1", "--controller", "classic", "--world-timeout", "10",
                              "--save-memory", (dir / "robot.pb").string(), "--dds", "fastdds", "--domain",
                              std::to_string(domain)}),
                        alsa_path, (dir / "robot.log").string());
  // Secure participants take longer to match (the handshakes).
  std::this_thread::sleep_for(std::chrono::seconds(keystore.empty() ? 1 : 3));
  Spawned audio = Spawn(with({std::string(SHOAL_BINARY_DIR) + "/shoal-audio", "--id", "1", "--capture", "shoal_in",
                              "--playback", "shoal_out", "--seconds", "6", "--pace", "--dds", "fastdds", "--domain",
                              std::to_string(domain)}),
                        alsa_path, (dir / "audio.log").string());
  std::vector<msg::SensorReading> got;
  const int status = TakeUntilExit(audio.pid, reader, &got);
  ASSERT_EQ(status, 0) << Slurp((dir / "audio.log").string());
  // Discovery takes a moment: the first readings may be missed, the rest not.
  ASSERT_GE(got.size(), expected.size() - 6) << Slurp((dir / "audio.log").string());
  for (const auto& s : got) {
    EXPECT_EQ(s.robot_id, 1u);
    EXPECT_EQ(s.source, msg::SensorSource::kHardware);
    ASSERT_TRUE(expected.count(s.tick)) << "update " << s.tick << " was not valid in-process";
    EXPECT_EQ(s.left, expected[s.tick].first) << s.tick;
    EXPECT_EQ(s.right, expected[s.tick].second) << s.tick;
    EXPECT_DOUBLE_EQ(s.intensity, 0.5 * (s.left + s.right));
  }
  kill(robot.pid, SIGINT);
  kill(console.pid, SIGINT);
  ASSERT_EQ(robot.Wait(), 0) << Slurp((dir / "robot.log").string());
  console.Wait();
  // The robot acted on the same readings: its memory holds them, tick by tick.
  const memory::MemoryFile mem = memory::LoadMemory((dir / "robot.pb").string());
  ASSERT_GE(mem.pairs.size(), expected.size() - 6) << Slurp((dir / "robot.log").string());
  for (const auto& q : mem.pairs) {
    ASSERT_TRUE(expected.count(q.tick)) << q.tick;
    EXPECT_EQ(q.left, expected[q.tick].first) << q.tick;
    EXPECT_EQ(q.right, expected[q.tick].second) << q.tick;
    EXPECT_EQ(q.action, -1) << "the leader is to the left: classic logic turns left";
  }
  std::printf("robot 1 recorded %zu pairs; ", mem.pairs.size());
  std::printf("%zu readings received over DDS of %zu valid in-process; shoal-audio said: %s", got.size(), expected.size(),
              Slurp((dir / "audio.log").string()).c_str());
  // The robot's own chirp, 1200-1400 Hz, byte for byte.
  acoustics::ChirpParams own = lead;
  own.f_start = 1200;
  own.f_end = 1400;
  std::vector<float> tone(n);
  acoustics::ChirpSource(own).Render(0, tone);
  std::string want(n * 2, '\0');
  for (size_t i = 0; i < n; ++i) {
    const int16_t v = acoustics::ToPcm16(tone[i]);
    std::memcpy(&want[2 * i], &v, 2);
  }
  const std::string played = Slurp((dir / "out.raw").string());
  EXPECT_EQ(played.size(), want.size());
  EXPECT_TRUE(played == want) << "the played chirp differs from the rendered one";
}

TEST_F(AudioPath, ReadingsOverDdsAreTheListenersAndTheChirpIsPlayedExactly) { ReadingsOverDds(dir_, alsa_path_, "", 220); }

// The audio driver under DDS-Security, as its own role (it may publish
// sensor readings and read formations): the same readings reach the robot.
TEST_F(AudioPath, SecureTheSameReadingsReachTheRobot) {
  const std::string keys = (dir_ / "keys").string();
  const std::string cmd = std::string(SHOAL_MAKE_CERTS) + " '" + keys +
                          "' --robots 1 --farm 0 > '" + (dir_ / "make-certs.log").string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << Slurp((dir_ / "make-certs.log").string());
  ReadingsOverDds(dir_, alsa_path_, keys, 221);
}

// The test sound card (services/test/alsa_test_pcm.cc) as ALSA device `name`.
class TestCard : public AudioPath {
 protected:
  std::string Card(const std::string& name, const std::string& fields, const std::string& more_conf = "") {
    const std::string conf = (dir_ / (name + ".conf")).string();
    std::ofstream(conf) << "pcm_type.shoal_test { lib \"" << SHOAL_ALSA_TEST_PLUGIN << "\" }\n"
                        << "pcm." << name << " { type shoal_test file \"" << (dir_ / "card.raw").string() << "\" " << fields
                        << " }\n"
                        << more_conf;
    return "/usr/share/alsa/alsa.conf:" + conf;
  }
  // `n` frames of a leader's chirp, left ear louder, `channels` interleaved
  // with the ears on channels left_at and right_at (from 0); returns the
  // listener's readings on them. The first frames are the same whatever `n`.
  std::map<uint64_t, std::pair<double, double>> WriteCapture(double fs_hz, size_t n, unsigned channels,
                                                             acoustics::ListenerParams lp = {}, unsigned left_at = 0,
                                                             unsigned right_at = 1) {
    acoustics::ChirpParams lead;
    lead.sample_rate = fs_hz;
    lead.f_start = 300;
    lead.f_end = 500;
    const acoustics::ChirpSource leader(lead);
    std::vector<float> l(n), r(n);
    leader.Render(0, l, 0.05f);
    leader.Render(0, r, 0.03f);
    Rng noise(5);
    std::vector<int16_t> pcm(channels * n);
    for (size_t i = 0; i < n; ++i)
      for (unsigned c = 0; c < channels; ++c)
        pcm[channels * i + c] =
            acoustics::ToPcm16((c == left_at ? l[i] : c == right_at ? r[i] : 0.2f) + static_cast<float>(1e-3 * noise.Normal()));
    std::ofstream((dir_ / "card.raw").string(), std::ios::binary)
        .write(reinterpret_cast<const char*>(pcm.data()), static_cast<std::streamsize>(pcm.size() * 2));
    std::map<uint64_t, std::pair<double, double>> expected;
    lp.sample_rate = fs_hz;
    acoustics::Listener listener(lp, {{300, 500}});
    const double ref = acoustics::ReferencePower(lead, 0.1);
    std::vector<float> a(n), b(n);
    for (size_t i = 0; i < n; ++i)
      a[i] = pcm[channels * i + left_at] / 32768.0f, b[i] = pcm[channels * i + std::min(right_at, channels - 1)] / 32768.0f;
    listener.Push(a, b, [&](const acoustics::ListenerUpdate& u) {
      if (u.valid) expected[u.index] = {u.bands[0].left / ref, u.bands[0].right / ref};
    });
    return expected;
  }
  // Runs shoal-audio on `device` until it exits, collecting what it
  // publishes. Each test has a domain of its own (the integration tests use
  // 100-219), and only robot 1's hardware readings count.
  int RunAudio(int domain, const std::string& alsa_path, const std::string& device, const std::vector<std::string>& extra,
               std::vector<msg::SensorReading>* got, std::string* log) {
    auto dds = transport::Participant::Create({transport::Backend::kFastDds, domain, "audio-card-test"});
    auto reader = dds->CreateReader(transport::topics::kSensor);
    // device "": the scenario (in `extra`) names it.
    std::vector<std::string> args = {std::string(SHOAL_BINARY_DIR) + "/shoal-audio", "--id", "1",
                                     "--leader-band", "300-500", "--band", "1200-1400", "--pace",
                                     "--dds", "fastdds", "--domain", std::to_string(domain)};
    if (!device.empty()) args.insert(args.end(), {"--capture", device});
    args.insert(args.end(), extra.begin(), extra.end());
    const std::string log_path = (dir_ / ((device.empty() ? "scenario" : device) + ".log")).string();
    Spawned audio = Spawn(args, alsa_path, log_path);
    const int status = TakeUntilExit(audio.pid, reader, got);
    std::erase_if(*got, [](const msg::SensorReading& r) {
      return r.robot_id != 1 || r.source != msg::SensorSource::kHardware;
    });
    *log = Slurp(log_path);
    return status;
  }
};

TEST_F(TestCard, ItsOwnRateFourInputsAndShortReadsStillGiveTheListenersReadings) {
  // A card that runs at 16 kHz only, has four inputs and hands out at
  // most 37 frames a look: shoal-audio asks for 11025 Hz and two channels.
  // Its output is stereo only: the chirp goes out on both.
  const auto alsa = Card("card4", "rates [ 16000 ] channels_min 4 channels_max 4 chunk 37",
                         "pcm.stereo_out { type shoal_test file \"" + (dir_ / "stereo.raw").string() +
                             "\" rates [ 16000 ] channels_min 2 channels_max 2 }\n");
  // The ears are on its third and first inputs.
  const auto expected = WriteCapture(16000, 64000, 4, {}, 2, 0);
  ASSERT_GE(expected.size(), 10u);
  std::vector<msg::SensorReading> got;
  std::string log;
  ASSERT_EQ(RunAudio(221, alsa, "card4",
                     {"--seconds", "4", "--playback", "stereo_out", "--left-channel", "3", "--right-channel", "1"}, &got, &log), 0) << log;
  EXPECT_NE(log.find("runs at 16000 Hz, not 11025 Hz: listening at its rate"), std::string::npos) << log;
  EXPECT_NE(log.find("opens with 4 channels: channel 3 is the left ear, channel 1 the right, the rest are ignored"),
            std::string::npos)
      << log;
  ASSERT_GE(got.size(), expected.size() - 4) << log;
  for (const auto& r : got) {
    ASSERT_TRUE(expected.count(r.tick)) << "update " << r.tick << " was not valid in-process";
    EXPECT_EQ(r.left, expected.at(r.tick).first) << r.tick;
    EXPECT_EQ(r.right, expected.at(r.tick).second) << r.tick;
  }
  acoustics::ChirpParams own;
  own.sample_rate = 16000;
  own.f_start = 1200;
  own.f_end = 1400;
  std::vector<float> tone(64000);
  acoustics::ChirpSource(own).Render(0, tone);
  std::string want(tone.size() * 4, '\0');
  for (size_t i = 0; i < tone.size(); ++i) {
    const int16_t v = acoustics::ToPcm16(tone[i]);
    std::memcpy(&want[4 * i], &v, 2);
    std::memcpy(&want[4 * i + 2], &v, 2);
  }
  const std::string played = Slurp((dir_ / "stereo.raw").string());
  EXPECT_EQ(played.size(), want.size());
  EXPECT_TRUE(played == want) << "the chirp on both channels of the stereo output differs from the rendered one";
  std::printf("%zu of %zu readings over DDS equal the listener's at 16000 Hz; shoal-audio said: %s", got.size(),
              expected.size(), log.c_str());
}

TEST_F(TestCard, AMonoCardIsAOneLineError) {
  const auto alsa = Card("mono", "channels_min 1 channels_max 1");
  WriteCapture(11025, 11025, 1);
  std::vector<msg::SensorReading> got;
  std::string log;
  EXPECT_NE(RunAudio(222, alsa, "mono", {"--seconds", "1"}, &got, &log), 0);
  EXPECT_NE(log.find("shoal-audio: error: capture device 'mono': offers at most 1 channel, 2 needed (for the left and right ear)"),
            std::string::npos)
      << log;
  EXPECT_TRUE(got.empty());
}

TEST_F(TestCard, ABusyCardIsAOneLineError) {
  // The card takes one opener at a time, as hw:N does: while one shoal-audio
  // listens on it, a second is refused in one line.
  const auto alsa = Card("shared", "lock \"" + (dir_ / "card.lock").string() + "\"");
  WriteCapture(11025, 44100, 2);
  Spawned first = Spawn({std::string(SHOAL_BINARY_DIR) + "/shoal-audio", "--id", "1", "--capture", "shared", "--leader-band",
                         "300-500", "--band", "1200-1400", "--pace", "--seconds", "3", "--dds", "fastdds", "--domain", "228"},
                        alsa, (dir_ / "first.log").string());
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  std::vector<msg::SensorReading> got;
  std::string log;
  EXPECT_NE(RunAudio(228, alsa, "shared", {"--seconds", "1"}, &got, &log), 0);
  EXPECT_NE(log.find("shoal-audio: error: capture device 'shared': busy (another program has it open): Device or resource busy"),
            std::string::npos)
      << log;
  EXPECT_EQ(first.Wait(), 0) << Slurp((dir_ / "first.log").string());
}

TEST_F(TestCard, AStallingCaptureIsAnErrorThatSaysWhatItGaveFirst) {
  // Audio for 2.5 s, then nothing: no reading is made up after it.
  const auto alsa = Card("stalls", "stall_after 27562");
  const auto expected = WriteCapture(11025, 27562, 2);
  WriteCapture(11025, 44100, 2);
  std::vector<msg::SensorReading> got;
  std::string log;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(RunAudio(223, alsa, "stalls", {"--stall-timeout", "0.5"}, &got, &log), 0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // What it read: all the card gave but what is left in its buffer short of
  // a read's minimum (under a period).
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex("capture device 'stalls' delivered nothing for 0\\.5 s \\(stalled\\) after "
                                                   "([0-9]+) frames, ([0-9]+) readings published")))
      << log;
  EXPECT_LE(std::stoul(m[1]), 27562u);
  EXPECT_GT(std::stoul(m[1]), 27562u - 689u);
  EXPECT_EQ(std::stoul(m[2]), expected.size()) << log;
  EXPECT_LT(took, 10) << "gave up late";
  std::printf("gave up after %.2f s; shoal-audio said: %s", took, log.c_str());
  ASSERT_FALSE(got.empty());
  for (const auto& r : got) {
    ASSERT_TRUE(expected.count(r.tick)) << "update " << r.tick << " is from after the stall";
    EXPECT_EQ(r.left, expected.at(r.tick).first);
  }
}

TEST_F(TestCard, AnOverrunIsRecoveredAndCounted) {
  // At 2.5 s the card overruns and 300 frames are lost; the stream goes on.
  const auto alsa = Card("overruns", "xrun_at 27562 xrun_lost 300");
  // Frames still in the card's buffer when it overruns are lost with it:
  // the updates complete a period (689 frames) before are the listener's.
  const auto before_xrun = WriteCapture(11025, 27562 - 1024, 2);
  WriteCapture(11025, 55125, 2);
  std::vector<msg::SensorReading> got;
  std::string log;
  ASSERT_EQ(RunAudio(224, alsa, "overruns", {"--seconds", "4.5"}, &got, &log), 0) << log;
  EXPECT_NE(log.find(" 1 capture xruns recovered"), std::string::npos) << log;
  size_t before = 0, after = 0;
  uint64_t last = 0;
  for (const auto& r : got) {
    if (before_xrun.count(r.tick)) {
      ++before;
      EXPECT_EQ(r.left, before_xrun.at(r.tick).first) << r.tick;
    } else {
      ++after;
      EXPECT_GT(r.left, r.right) << "the left ear is the louder one throughout";
    }
    EXPECT_GE(r.tick, last) << "updates out of order";
    last = r.tick;
  }
  EXPECT_GE(before, 2u) << log;
  EXPECT_GE(after, 6u) << log;
  std::printf("%zu readings before the overrun, %zu after; shoal-audio said: %s", before, after, log.c_str());
}

TEST_F(TestCard, TheScenarioNamesTheDevicesAndTheListener) {
  // The robot's card and the listener come from the scenario file, as a
  // fleet would configure it; the command line names only the robot.
  const auto alsa = Card("robot1_mics", "");
  const std::string scenario = (dir_ / "fleet.txtpb").string();
  std::ofstream(scenario) << "formation { robots: 4 acoustics { update_hz: 8 average_s: 0.5 } }\n"
                          << "audio {\n  device { robot_id: 1 capture: \"robot1_mics\" left_channel: 2 right_channel: 1 }\n"
                          << "  device { robot_id: 2 capture: \"robot2_mics\" }\n}\n";
  acoustics::ListenerParams lp;
  lp.update_hz = 8;
  lp.average_s = 0.5;
  const auto expected = WriteCapture(11025, 33075, 2, lp, 1, 0);
  std::vector<msg::SensorReading> got;
  std::string log;
  ASSERT_EQ(RunAudio(225, alsa, "", {"--scenario", scenario, "--seconds", "3"}, &got, &log), 0) << log;
  EXPECT_NE(log.find("listening on 'robot1_mics'"), std::string::npos) << log;
  ASSERT_GE(got.size(), expected.size() - 4) << log;
  for (const auto& r : got) {
    ASSERT_TRUE(expected.count(r.tick)) << "update " << r.tick << " was not valid in-process";
    EXPECT_EQ(r.left, expected.at(r.tick).first) << r.tick;
  }
  // A robot the scenario has no device for is told what to add.
  std::ofstream(scenario) << "audio {\n  device { robot_id: 2 capture: \"robot2_mics\" }\n}\n";
  got.clear();
  EXPECT_NE(RunAudio(225, alsa, "", {"--scenario", scenario, "--seconds", "1"}, &got, &log), 0);
  EXPECT_NE(log.find("fleet.txtpb:2:3: audio has no device { robot_id: 1 capture: \"...\" }: add one or give --capture"),
            std::string::npos)
      << log;
  // Two devices for one robot, and one that says not whose it is.
  std::ofstream(scenario) << "audio {\n  device { robot_id: 1 capture: \"a\" }\n  device { robot_id: 1 capture: \"b\" }\n}\n";
  EXPECT_NE(RunAudio(225, alsa, "", {"--scenario", scenario, "--seconds", "1"}, &got, &log), 0);
  EXPECT_NE(log.find("fleet.txtpb:3:12: robot_id = 1: a second device for this robot"), std::string::npos) << log;
  std::ofstream(scenario) << "audio {\n  device { capture: \"a\" }\n}\n";
  EXPECT_NE(RunAudio(225, alsa, "", {"--scenario", scenario, "--seconds", "1"}, &got, &log), 0);
  EXPECT_NE(log.find("fleet.txtpb:2:12: device: robot_id: expected the id of the robot"), std::string::npos) << log;
}

TEST_F(AudioPath, AMissingDeviceIsAOneLineError) {
  Spawned audio = Spawn({std::string(SHOAL_BINARY_DIR) + "/shoal-audio", "--id", "1", "--capture", "no_such_device",
                         "--leader-band", "300-500", "--band", "1200-1400", "--seconds", "1", "--dds", "fastdds", "--domain", "226"},
                        alsa_path_, (dir_ / "missing.log").string());
  EXPECT_NE(audio.Wait(), 0);
  const std::string log = Slurp((dir_ / "missing.log").string());
  EXPECT_NE(log.find("shoal-audio: error: capture device 'no_such_device': cannot open"), std::string::npos) << log;
}

TEST_F(AudioPath, WithoutBandsAndNoConsoleItSaysWhatIsMissing) {
  Spawned audio = Spawn({std::string(SHOAL_BINARY_DIR) + "/shoal-audio", "--id", "1", "--capture", "shoal_in",
                         "--assignment-timeout", "1", "--seconds", "1", "--dds", "fastdds", "--domain", "227"},
                        alsa_path_, (dir_ / "nobands.log").string());
  EXPECT_NE(audio.Wait(), 0);
  const std::string log = Slurp((dir_ / "nobands.log").string());
  EXPECT_NE(log.find("no formation assignment with bands for robot 1"), std::string::npos) << log;
}

}  // namespace
}  // namespace shoal
