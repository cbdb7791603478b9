#include "world_sensors.h"

#include <sys/wait.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <functional>
#include <random>

#include "nadine/audio/wav_file.h"
#include "nadine/common/clock.h"

namespace nadine::demo {

namespace fs = std::filesystem;
using SteadyClock = std::chrono::steady_clock;

namespace {

constexpr int kWidth = 640, kHeight = 480;
constexpr double kRoomNoise = 12.0;  // standard deviation of a quiet room, far below speech

std::shared_ptr<const std::vector<std::uint8_t>> encode(const cv::Mat& scene) {
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", scene, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
  return std::make_shared<const std::vector<std::uint8_t>>(std::move(jpeg));
}

cv::Mat wall() {
  // A plain wall with a soft vertical gradient, like an evenly lit room.
  cv::Mat scene(kHeight, kWidth, CV_8UC3);
  for (int y = 0; y < kHeight; ++y) {
    const int shade = 135 - y / 12;
    scene.row(y).setTo(cv::Scalar(shade - 5, shade, shade + 5));
  }
  return scene;
}

// Runs argv without a shell; true when it exited 0.
bool run_program(const std::vector<std::string>& argv) {
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// Linear interpolation to the microphone's rate (flite's voices are 8 or 16 kHz).
std::vector<std::int16_t> to_mic_rate(const audio::PcmAudio& pcm) {
  const std::size_t frames = pcm.frames();
  std::vector<std::int16_t> mono(frames);
  for (std::size_t i = 0; i < frames; ++i) mono[i] = pcm.samples[i * pcm.format.channels];
  if (static_cast<int>(pcm.format.sample_rate) == WorldMicrophone::kSampleRate || frames < 2) return mono;
  const double step = static_cast<double>(pcm.format.sample_rate) / WorldMicrophone::kSampleRate;
  std::vector<std::int16_t> out;
  for (double t = 0; t < static_cast<double>(frames - 1); t += step) {
    const auto i = static_cast<std::size_t>(t);
    const double f = t - static_cast<double>(i);
    out.push_back(static_cast<std::int16_t>(mono[i] * (1 - f) + mono[i + 1] * f));
  }
  return out;
}

}  // namespace

// ------------------------------------------------------------------------------------ camera

Result<std::unique_ptr<WorldCamera>> WorldCamera::create(std::shared_ptr<dds::Participant> participant, double fps) {
  std::unique_ptr<WorldCamera> self(new WorldCamera());
  auto frames = dds::Publisher<nadine::VideoFrame>::create(std::move(participant), dds::topics::kVideoFrame);
  if (!frames) return frames.error();
  self->frames_ = std::move(frames).value();
  self->jpeg_ = encode(wall());
  self->thread_ = std::thread([raw = self.get(), fps] { raw->run(fps); });
  return self;
}

WorldCamera::~WorldCamera() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

Status WorldCamera::show(const FaceImage& face) {
  const cv::Mat image = cv::imread(face.image, cv::IMREAD_COLOR);
  if (image.empty()) return make_error(ErrorCode::kNotFound, "cannot read the face image " + face.image);
  cv::Rect crop(0, 0, image.cols, image.rows);
  if (face.crop.size() == 4) crop = cv::Rect(face.crop[0], face.crop[1], face.crop[2], face.crop[3]);
  if ((crop & cv::Rect(0, 0, image.cols, image.rows)) != crop || crop.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "the crop lies outside " + face.image);
  }
  cv::Mat person;
  cv::resize(image(crop), person, cv::Size(), face.scale, face.scale, cv::INTER_AREA);
  if (person.cols > kWidth || person.rows > kHeight) {
    return make_error(ErrorCode::kInvalidArgument, face.image + " is larger than the 640x480 scene after scaling");
  }
  cv::Mat scene = wall();
  // Standing in front of the robot: centred, head a little above the middle.
  const int x = (kWidth - person.cols) / 2, y = std::max(0, (kHeight - person.rows) / 2 - 30);
  person.copyTo(scene(cv::Rect(x, y, person.cols, person.rows)));
  auto jpeg = encode(scene);
  std::lock_guard lock(mutex_);
  jpeg_ = std::move(jpeg);
  return {};
}

void WorldCamera::show_nobody() {
  auto jpeg = encode(wall());
  std::lock_guard lock(mutex_);
  jpeg_ = std::move(jpeg);
}

void WorldCamera::run(double fps) {
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / fps));
  auto next = SteadyClock::now();
  nadine::VideoFrame frame;
  frame.camera_id(0);
  frame.width(kWidth);
  frame.height(kHeight);
  frame.encoding("jpeg");
  for (std::uint32_t seq = 0; !stop_; ++seq) {
    {
      std::lock_guard lock(mutex_);
      frame.data(*jpeg_);
    }
    frame.seq(seq);
    frame.stamp(SystemClock::instance().now());
    frames_->write(frame);
    next += period;
    std::this_thread::sleep_until(next);
  }
}

// -------------------------------------------------------------------------------- microphone

Result<std::unique_ptr<WorldMicrophone>> WorldMicrophone::create(std::shared_ptr<dds::Participant> participant,
                                                                  double echo_gain) {
  std::unique_ptr<WorldMicrophone> self(new WorldMicrophone());
  if (echo_gain > 0) {
    audio::SpeakerEchoConfig echo;
    echo.enabled = true;
    echo.gain = echo_gain;
    self->echo_ = std::make_unique<audio::SpeakerEcho>(echo);
    auto voice = dds::Subscriber<nadine::AudioChunk>::create(
        participant, dds::topics::kAudioOut, [raw = self.get()](const nadine::AudioChunk& c) {
          std::lock_guard lock(raw->mutex_);
          raw->echo_->add_playback(c.stamp(), c.sample_rate(), c.channels(), c.samples());
        });
    if (!voice) return voice.error();
    self->robot_voice_ = std::move(voice).value();
  }
  auto chunks = dds::Publisher<nadine::AudioChunk>::create(std::move(participant), dds::topics::kAudioChunk);
  if (!chunks) return chunks.error();
  self->chunks_ = std::move(chunks).value();
  self->thread_ = std::thread([raw = self.get()] { raw->run(); });
  return self;
}

WorldMicrophone::~WorldMicrophone() {
  stop_ = true;
  drained_.notify_all();
  if (thread_.joinable()) thread_.join();
  robot_voice_.reset();  // its callback uses echo_ and mutex_
}

std::int64_t WorldMicrophone::last_line_started() const {
  std::lock_guard lock(mutex_);
  return line_started_;
}

Result<double> WorldMicrophone::say(const std::string& text, const std::string& voice, const std::string& work_dir) {
  const bool plain_voice = !voice.empty() && std::all_of(voice.begin(), voice.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_';
  });
  if (!plain_voice) return make_error(ErrorCode::kInvalidArgument, "flite voice '" + voice + "' is not a voice name");
  int index = 0;
  {
    std::lock_guard lock(mutex_);
    index = ++rendered_;
  }
  const fs::path wav = fs::path(work_dir) / ("speech-" + std::to_string(index) + ".wav");
  if (!run_program({"flite", "-voice", voice, "-t", text, "-o", wav.string()})) {
    return make_error(ErrorCode::kUnavailable, "flite could not speak with voice " + voice + " (is the flite package installed?)");
  }
  auto pcm = audio::read_wav_file(wav);
  if (!pcm) return pcm.error();
  const std::vector<std::int16_t> speech = to_mic_rate(*pcm);
  // The line with its own stretch of room before and after it, the room's noise seeded by the
  // line's text: the microphone then carries the same samples for the same line in every run
  // (asr-bridge's pre-roll included), whatever the timing, so what pocketsphinx hears is repeatable.
  std::mt19937 rng(static_cast<std::uint32_t>(std::hash<std::string>{}(voice + "|" + text)));
  std::normal_distribution<double> room(0.0, kRoomNoise);
  const std::size_t lead = kSampleRate / 2, tail = kSampleRate / 5;  // 500 ms > the 300 ms pre-roll
  std::vector<std::int16_t> line;
  line.reserve(lead + speech.size() + tail);
  for (std::size_t i = 0; i < lead + speech.size() + tail; ++i) {
    const double voice_sample = i >= lead && i < lead + speech.size() ? speech[i - lead] : 0.0;
    line.push_back(static_cast<std::int16_t>(std::clamp(voice_sample + room(rng), -32768.0, 32767.0)));
  }
  std::lock_guard lock(mutex_);
  line_lead_left_ = pending_.size() + lead;
  line_started_ = 0;
  pending_.insert(pending_.end(), line.begin(), line.end());
  return static_cast<double>(speech.size()) / kSampleRate;
}

void WorldMicrophone::wait_until_quiet() {
  std::unique_lock lock(mutex_);
  drained_.wait(lock, [&] { return pending_.empty() || stop_; });
}

void WorldMicrophone::run() {
  constexpr int kChunk = kSampleRate / 50;  // 20 ms
  std::mt19937 rng(7);
  std::normal_distribution<double> room(0.0, kRoomNoise);
  nadine::AudioChunk chunk;
  chunk.mic_id(0);
  chunk.sample_rate(kSampleRate);
  chunk.channels(1);
  std::vector<std::int16_t> samples(kChunk);
  auto next = SteadyClock::now();
  audio::AudioChunk room_chunk;  // the same chunk, for the room's echo
  room_chunk.mic_id = 0;
  room_chunk.sample_rate = kSampleRate;
  room_chunk.channels = 1;
  for (std::uint32_t seq = 0; !stop_; ++seq) {
    bool now_quiet = false;
    const std::int64_t stamp = SystemClock::instance().now();
    {
      std::lock_guard lock(mutex_);
      for (int i = 0; i < kChunk; ++i) {
        if (!pending_.empty()) {  // a line, its room noise already in it
          samples[i] = pending_.front();
          pending_.pop_front();
          if (line_lead_left_ > 0 && --line_lead_left_ == 0)
            line_started_ = stamp + static_cast<std::int64_t>(i + 1) * 1'000'000'000 / kSampleRate;
        } else {
          samples[i] = static_cast<std::int16_t>(std::clamp(room(rng), -32768.0, 32767.0));
        }
      }
      now_quiet = pending_.empty();
      if (echo_) {
        room_chunk.seq = seq;
        room_chunk.stamp = stamp;
        room_chunk.samples = samples;
        echo_->mix_into(room_chunk);
        samples = room_chunk.samples;
      }
    }
    chunk.seq(seq);
    chunk.stamp(stamp);
    chunk.samples(samples);
    chunks_->write(chunk);
    if (now_quiet) drained_.notify_all();
    next += std::chrono::milliseconds(20);
    std::this_thread::sleep_until(next);
  }
}

}  // namespace nadine::demo
