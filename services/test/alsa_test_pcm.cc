// A sound card for tests, as an ALSA external (ioplug) PCM plugin, for what
// file-backed PCMs do not do and real cards do: it accepts only the rates
// and channel counts it is configured with; its capture is ready to poll
// only while started and holding frames (a prepared capture never is); and
// the capture can read short, overrun or stall. shoal-audio opens it by
// name through ALSA's code paths as it opens hw:1,0. Not modelled: a clock
// (frames come as fast as they are read: pace by your own) and playback
// that blocks (it takes every frame at once). Configured in an asoundrc:
//
//   pcm_type.shoal_test { lib "/path/libasound_module_pcm_shoal_test.so" }
//   pcm.card { type shoal_test
//              file "in.raw"         # capture: S16_LE frames to deliver; playback: where to write
//              rates [ 16000 48000 ] # default: any
//              channels_min 2 channels_max 2
//              chunk 37              # capture: at most this many new frames per look (short reads)
//              stall_after 22050     # capture: no more frames after this many
//              xrun_at 11025         # capture: one overrun after this many; xrun_lost frames vanish
//              xrun_lost 300
//              lock "card.lock" }     # one opener at a time, like hw:N (else -EBUSY)
#include <alsa/asoundlib.h>
#include <alsa/pcm_external.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

struct TestPcm {
  snd_pcm_ioplug_t io{};
  std::string file;
  FILE* f = nullptr;
  int poll_pipe[2] = {-1, -1};
  int lock_fd = -1;
  bool ready = false;  // a byte waits in the pipe
  std::vector<unsigned> rates;
  unsigned channels_min = 1, channels_max = 8;
  long chunk = 0, stall_after = -1, xrun_at = -1, xrun_lost = 0;
  // Capture: frames the "hardware" has produced since the stream was
  // prepared, and in all (for stall_after and xrun_at).
  snd_pcm_uframes_t produced = 0;
  long total = 0;
  bool xrun_done = false;
};

TestPcm* Self(snd_pcm_ioplug_t* io) { return static_cast<TestPcm*>(io->private_data); }

// The poll descriptor is readable exactly when `ready`, as a card's is when
// it has frames for the reader (capture) or room for the writer (playback).
void SetReady(TestPcm* p, bool ready) {
  char c = 'x';
  if (ready && !p->ready && write(p->poll_pipe[1], &c, 1) == 1) p->ready = true;
  if (!ready && p->ready && read(p->poll_pipe[0], &c, 1) == 1) p->ready = false;
}

bool Stalled(const TestPcm* p) { return p->stall_after >= 0 && p->total >= p->stall_after; }

int Start(snd_pcm_ioplug_t* io) {
  TestPcm* p = Self(io);
  if (io->stream == SND_PCM_STREAM_CAPTURE) SetReady(p, !Stalled(p));
  return 0;
}

int Stop(snd_pcm_ioplug_t* io) {
  if (io->stream == SND_PCM_STREAM_CAPTURE) SetReady(Self(io), false);
  return 0;
}

snd_pcm_sframes_t Pointer(snd_pcm_ioplug_t* io) {
  TestPcm* p = Self(io);
  if (io->stream == SND_PCM_STREAM_PLAYBACK) {
    // Consumes everything written at once, like the null device; the
    // position runs to the boundary (SND_PCM_IOPLUG_FLAG_BOUNDARY_WA), so a
    // whole buffer written at once is not mistaken for none.
    return static_cast<snd_pcm_sframes_t>(io->appl_ptr);
  }
  if (io->state != SND_PCM_STATE_RUNNING) return static_cast<snd_pcm_sframes_t>(p->produced % io->buffer_size);
  if (p->xrun_at >= 0 && !p->xrun_done && p->total >= p->xrun_at) {
    p->xrun_done = true;
    // The frames that arrived while nobody read are lost, as on a card.
    if (p->f) std::fseek(p->f, p->xrun_lost * 2L * io->channels, SEEK_CUR);
    return -EPIPE;
  }
  const snd_pcm_uframes_t avail = p->produced - io->appl_ptr;
  long more = static_cast<long>(io->buffer_size - avail);
  // A card delivers a period at a time; never a whole buffer at once, which
  // would leave the position where it was.
  more = std::min(more, static_cast<long>(io->period_size));
  if (p->chunk > 0) more = std::min(more, p->chunk);
  if (p->stall_after >= 0) more = std::min(more, std::max(0L, p->stall_after - p->total));
  if (p->xrun_at >= 0 && !p->xrun_done) more = std::min(more, std::max(0L, p->xrun_at - p->total));
  p->produced += static_cast<snd_pcm_uframes_t>(more);
  p->total += more;
  if (Stalled(p)) SetReady(p, false);
  return static_cast<snd_pcm_sframes_t>(p->produced % io->buffer_size);
}

snd_pcm_sframes_t Transfer(snd_pcm_ioplug_t* io, const snd_pcm_channel_area_t* areas, snd_pcm_uframes_t offset,
                           snd_pcm_uframes_t size) {
  TestPcm* p = Self(io);
  auto* base = static_cast<int16_t*>(areas[0].addr) + (areas[0].first / 16) + offset * io->channels;
  const size_t n = static_cast<size_t>(size) * io->channels;
  if (io->stream == SND_PCM_STREAM_PLAYBACK) {
    if (p->f && std::fwrite(base, 2, n, p->f) != n) return -EIO;
    return static_cast<snd_pcm_sframes_t>(size);
  }
  const size_t got = p->f ? std::fread(base, 2, n, p->f) : 0;
  std::fill(base + got, base + n, int16_t{0});  // past the file's end the room is silent
  return static_cast<snd_pcm_sframes_t>(size);
}

int Prepare(snd_pcm_ioplug_t* io) {
  TestPcm* p = Self(io);
  p->produced = 0;
  if (io->stream == SND_PCM_STREAM_CAPTURE) SetReady(p, false);
  return 0;
}

int Close(snd_pcm_ioplug_t* io) {
  TestPcm* p = Self(io);
  if (p->f) std::fclose(p->f);
  if (p->poll_pipe[0] >= 0) close(p->poll_pipe[0]), close(p->poll_pipe[1]);
  if (p->lock_fd >= 0) close(p->lock_fd);
  delete p;
  return 0;
}

const snd_pcm_ioplug_callback_t kCallbacks = [] {
  snd_pcm_ioplug_callback_t c{};
  c.start = Start;
  c.stop = Stop;
  c.pointer = Pointer;
  c.transfer = Transfer;
  c.prepare = Prepare;
  c.close = Close;
  return c;
}();

int Number(snd_config_t* n, long* out) {
  if (snd_config_get_integer(n, out) < 0) {
    SNDERR("shoal_test: %s: expected an integer", [&] {
      const char* id = "";
      snd_config_get_id(n, &id);
      return id;
    }());
    return -EINVAL;
  }
  return 0;
}

}  // namespace

extern "C" {

SND_PCM_PLUGIN_DEFINE_FUNC(shoal_test) {
  (void)root;
  auto* p = new TestPcm;
  snd_config_iterator_t i, next;
  int err = 0;
  snd_config_for_each(i, next, conf) {
    snd_config_t* n = snd_config_iterator_entry(i);
    const char* id = nullptr;
    if (snd_config_get_id(n, &id) < 0) continue;
    const std::string key = id;
    long v = 0;
    if (key == "comment" || key == "type" || key == "hint") continue;
    if (key == "file") {
      const char* s = nullptr;
      if (snd_config_get_string(n, &s) < 0) err = -EINVAL;
      else p->file = s;
    } else if (key == "rates") {
      snd_config_iterator_t j, jn;
      snd_config_for_each(j, jn, n) {
        if ((err = Number(snd_config_iterator_entry(j), &v)) < 0) break;
        p->rates.push_back(static_cast<unsigned>(v));
      }
    } else if (key == "channels_min" || key == "channels_max") {
      if ((err = Number(n, &v)) == 0) (key == "channels_min" ? p->channels_min : p->channels_max) = static_cast<unsigned>(v);
    } else if (key == "lock") {
      const char* path = nullptr;
      if (snd_config_get_string(n, &path) < 0) {
        err = -EINVAL;
      } else {
        p->lock_fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (p->lock_fd < 0) err = -errno;
        else if (flock(p->lock_fd, LOCK_EX | LOCK_NB) < 0) err = -EBUSY;
      }
    } else if (key == "chunk") {
      err = Number(n, &p->chunk);
    } else if (key == "stall_after") {
      err = Number(n, &p->stall_after);
    } else if (key == "xrun_at") {
      err = Number(n, &p->xrun_at);
    } else if (key == "xrun_lost") {
      err = Number(n, &p->xrun_lost);
    } else {
      SNDERR("shoal_test: unknown field %s", id);
      err = -EINVAL;
    }
    if (err < 0) break;
  }
  if (err == 0 && !p->file.empty()) {
    p->f = std::fopen(p->file.c_str(), stream == SND_PCM_STREAM_CAPTURE ? "rb" : "wb");
    if (!p->f) err = -errno;
  }
  if (err == 0 && pipe(p->poll_pipe) < 0) err = -errno;
  if (err == 0 && stream == SND_PCM_STREAM_PLAYBACK) SetReady(p, true);
  if (err < 0) {
    if (p->f) std::fclose(p->f);
    if (p->poll_pipe[0] >= 0) close(p->poll_pipe[0]), close(p->poll_pipe[1]);
    if (p->lock_fd >= 0) close(p->lock_fd);
    delete p;
    return err;
  }
  p->io.version = SND_PCM_IOPLUG_VERSION;
  p->io.name = "shoal test sound card";
  if (stream == SND_PCM_STREAM_PLAYBACK) p->io.flags = SND_PCM_IOPLUG_FLAG_BOUNDARY_WA;
  p->io.callback = &kCallbacks;
  p->io.private_data = p;
  p->io.poll_fd = p->poll_pipe[0];
  p->io.poll_events = POLLIN;
  if ((err = snd_pcm_ioplug_create(&p->io, name, stream, mode)) < 0) {
    if (p->f) std::fclose(p->f);
    close(p->poll_pipe[0]), close(p->poll_pipe[1]);
    if (p->lock_fd >= 0) close(p->lock_fd);
    delete p;
    return err;
  }
  const unsigned access[] = {SND_PCM_ACCESS_RW_INTERLEAVED};
  const unsigned format[] = {SND_PCM_FORMAT_S16_LE};
  snd_pcm_ioplug_set_param_list(&p->io, SND_PCM_IOPLUG_HW_ACCESS, 1, access);
  snd_pcm_ioplug_set_param_list(&p->io, SND_PCM_IOPLUG_HW_FORMAT, 1, format);
  snd_pcm_ioplug_set_param_minmax(&p->io, SND_PCM_IOPLUG_HW_CHANNELS, p->channels_min, p->channels_max);
  if (!p->rates.empty())
    snd_pcm_ioplug_set_param_list(&p->io, SND_PCM_IOPLUG_HW_RATE, static_cast<unsigned>(p->rates.size()), p->rates.data());
  else
    snd_pcm_ioplug_set_param_minmax(&p->io, SND_PCM_IOPLUG_HW_RATE, 4000, 192000);
  snd_pcm_ioplug_set_param_minmax(&p->io, SND_PCM_IOPLUG_HW_PERIOD_BYTES, 64, 1 << 20);
  snd_pcm_ioplug_set_param_minmax(&p->io, SND_PCM_IOPLUG_HW_PERIODS, 2, 64);
  *pcmp = p->io.pcm;
  return 0;
}

SND_PCM_PLUGIN_SYMBOL(shoal_test)

}  // extern "C"
