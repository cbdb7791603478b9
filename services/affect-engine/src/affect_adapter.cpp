#include "affect_adapter.h"

#include <algorithm>

#include "nadine/common/lifecycle.h"
#include "nadine/common/log.h"
#include "nadine/dds/topics.h"

namespace nadine::affect {
namespace {

nadine::Pad to_pad(const affect::Pad& v) {
  nadine::Pad out;
  out.p(v[kP]);
  out.a(v[kA]);
  out.d(v[kD]);
  return out;
}

}  // namespace

AffectAdapter::AffectAdapter(const AffectConfig& config, const Clock& clock)
    : clock_(clock), service_(config, clock) {}

AffectAdapter::~AffectAdapter() {
  // Subscribers first: their callbacks touch the inbox.
  users_.reset();
  responses_.reset();
}

Result<std::unique_ptr<AffectAdapter>> AffectAdapter::create(std::shared_ptr<dds::Participant> participant,
                                                             const AffectConfig& config, const Clock& clock) {
  std::unique_ptr<AffectAdapter> self(new AffectAdapter(config, clock));
  AffectAdapter* raw = self.get();
  auto publisher = dds::Publisher<nadine::AffectState>::create(participant, dds::topics::kAffectState);
  if (!publisher) return publisher.error();
  self->publisher_ = std::move(publisher).value();

  auto responses = dds::Subscriber<nadine::RobotResponse>::create(
      participant, dds::topics::kRobotResponse, [raw](const nadine::RobotResponse& response) {
        // The appraisal is meaningful on the last segment of a response only.
        if (!response.is_last_segment()) return;
        const nadine::Appraisal& a = response.appraisal();
        raw->enqueue(QueuedAppraisal{Appraisal{a.emotion().to_string(), static_cast<double>(a.intensity()),
                                               a.cause_user_id().to_string()},
                                     raw->clock_.now()});
      });
  if (!responses) return responses.error();
  self->responses_ = std::move(responses).value();

  if (config.contagion.enabled) {
    auto users = dds::Subscriber<nadine::UserState>::create(
        participant, dds::topics::kUserState, [raw](const nadine::UserState& user) {
          if (!user.present() || user.emotion().size() == 0) return;
          raw->enqueue(
              QueuedPerception{PerceivedEmotion{user.user_id().to_string(), user.emotion().to_string(),
                                                static_cast<double>(user.emotion_confidence())},
                               raw->clock_.now()});
        });
    if (!users) return users.error();
    self->users_ = std::move(users).value();
  }
  return self;
}

void AffectAdapter::enqueue(Input input) {
  {
    std::lock_guard lock(inbox_mutex_);
    inbox_.push_back(std::move(input));
    ++inputs_received_;
  }
  inbox_ready_.notify_all();
}

std::int64_t AffectAdapter::inputs_received() const {
  std::lock_guard lock(inbox_mutex_);
  return inputs_received_;
}

bool AffectAdapter::process() {
  std::deque<Input> inputs;
  {
    std::lock_guard lock(inbox_mutex_);
    inputs.swap(inbox_);
  }
  for (const Input& input : inputs) {
    if (const auto* queued = std::get_if<QueuedAppraisal>(&input)) {
      const Result<double> stored = service_.on_appraisal(queued->appraisal, queued->received);
      if (!stored) {
        log::warn("appraisal rejected: {}", stored.error().message);
      } else {
        log::debug("appraisal {} {:.3f} from '{}' stored at {:.3f}", queued->appraisal.emotion,
                   queued->appraisal.intensity, queued->appraisal.cause_user_id, *stored);
      }
    } else {
      const auto& perceived = std::get<QueuedPerception>(input);
      const Result<bool> fed = service_.on_user_emotion(perceived.perceived, perceived.received);
      if (!fed) log::warn("perceived emotion rejected: {}", fed.error().message);
    }
  }
  const std::optional<AffectSnapshot> snapshot = service_.poll();
  if (!snapshot) return false;
  if (!publisher_->write(to_message(*snapshot, service_.stamp_of(*snapshot)))) return false;
  ++published_;
  return true;
}

void AffectAdapter::wait_for_work(std::chrono::milliseconds max_wait) {
  const Nanos until = std::min(service_.next_wakeup(), clock_.now() + max_wait.count() * kNanosPerMilli);
  const Nanos wait = std::max<Nanos>(0, until - clock_.now());
  std::unique_lock lock(inbox_mutex_);
  inbox_ready_.wait_for(lock, std::chrono::nanoseconds(wait), [&] { return !inbox_.empty(); });
}

void AffectAdapter::run_until_stopped() {
  while (!stop_requested()) {
    process();
    // Short waits so a stop request is seen quickly; inputs wake the loop at once.
    wait_for_work(std::chrono::milliseconds(100));
  }
}

nadine::AffectState AffectAdapter::to_message(const AffectSnapshot& s, Nanos stamp) {
  nadine::AffectState out;
  out.stamp(stamp);
  nadine::Emotion emotion;
  emotion.label(to_string(s.emotion));
  emotion.intensity(s.emotion_intensity);
  emotion.pad(to_pad(s.emotion_pad));
  out.emotion(emotion);
  nadine::Mood mood;
  mood.pad(to_pad(s.mood));
  mood.octant(s.mood_octant);
  mood.strength(s.mood_strength);
  out.mood(mood);
  out.default_mood(to_pad(s.default_mood));
  nadine::Personality personality;
  personality.openness(s.personality.o);
  personality.conscientiousness(s.personality.c);
  personality.extraversion(s.personality.e);
  personality.agreeableness(s.personality.a);
  personality.neuroticism(s.personality.n);
  out.personality(personality);
  return out;
}

}  // namespace nadine::affect
