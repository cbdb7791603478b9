#pragma once
// DashboardAdapter: subscribes the topics the dashboard shows and feeds DashboardState. The DDS
// listener callbacks only convert the message and call the (thread-safe, short) state methods.
#include <memory>
#include <vector>

#include "nadine/common/result.h"
#include "nadine/dashboard/dashboard_state.h"
#include "nadine/dashboard/face_crops.h"
#include "nadine/dds/endpoint.h"

namespace nadine::dashboard {

class DashboardAdapter {
 public:
  static Result<std::unique_ptr<DashboardAdapter>> create(std::shared_ptr<dds::Participant> participant,
                                                          DashboardState& state, FaceCrops* crops = nullptr);
  ~DashboardAdapter();

  // Message -> state event conversions (public for tests).
  static ResponseEvent to_event(const nadine::RobotResponse& r);
  static UserEvent to_event(const nadine::UserState& u);
  static AffectEvent to_event(const nadine::AffectState& a);
  static HeartbeatEvent to_event(const nadine::Heartbeat& h);

 private:
  explicit DashboardAdapter(DashboardState& state) : state_(state) {}
  template <class T, class F>
  Status subscribe(const std::shared_ptr<dds::Participant>& participant, const dds::TopicSpec& topic, F on_sample);

  DashboardState& state_;
  std::vector<std::shared_ptr<void>> subscribers_;
};

}  // namespace nadine::dashboard
