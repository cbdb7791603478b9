#pragma once
// DashboardServer: the HTTP side of the dashboard on a loopback address (cpp-httplib, hidden in
// the .cpp). GET / is the page (web/index.html, embedded at build time), GET /api/state the
// snapshot, GET /events the Server-Sent Events stream: first a "snapshot" event, then every
// incremental event of DashboardState, with a comment line as keep-alive.
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "nadine/common/result.h"
#include "nadine/dashboard/dashboard_state.h"
#include "nadine/dashboard/face_crops.h"

namespace nadine::dashboard {

// The embedded page (generated from web/index.html).
const std::string& index_html();

class DashboardServer {
 public:
  // Binds host:port (port 0: the OS picks one) and serves on a background thread. With `crops`,
  // GET /api/face/<user_id>.jpg serves that person's face (404 when there is none yet).
  static Result<std::unique_ptr<DashboardServer>> start(DashboardState& state, const ListenAddress& address,
                                                        const FaceCrops* crops = nullptr);
  ~DashboardServer();  // stops, closes open SSE streams, joins

  int port() const { return port_; }
  const std::string& host() const { return host_; }
  std::string url() const { return "http://" + host_ + ":" + std::to_string(port_) + "/"; }
  void stop();

 private:
  struct Impl;
  explicit DashboardServer(DashboardState& state);

  DashboardState& state_;
  std::unique_ptr<Impl> impl_;
  std::string host_;
  int port_ = 0;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace nadine::dashboard
