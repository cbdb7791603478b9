#include <curl/curl.h>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <optional>

#include "nadine/llm/http_transport.h"

namespace nadine::llm {
namespace {

constexpr std::size_t kErrorBodyCap = 64 * 1024;

struct CurlGlobal {
  CurlGlobal() { curl_global_init(CURL_GLOBAL_DEFAULT); }
};

// One multi handle per easy handle: in the multi interface the connection cache lives in the
// multi handle, so keeping the pair alive keeps the keep-alive connection.
struct CurlSlot {
  CURLM* multi = nullptr;
  CURL* easy = nullptr;
  CurlSlot() : multi(curl_multi_init()), easy(curl_easy_init()) {}
  ~CurlSlot() {
    if (easy) curl_easy_cleanup(easy);
    if (multi) curl_multi_cleanup(multi);
  }
  CurlSlot(const CurlSlot&) = delete;
  CurlSlot& operator=(const CurlSlot&) = delete;
};

struct TransferState {
  const BodyCallback* on_body = nullptr;
  const CancelToken* cancel = nullptr;
  CURL* easy = nullptr;
  HttpResponse response;
  bool status_known = false;
  bool aborted_by_receiver = false;
  bool got_body_byte = false;
  std::chrono::steady_clock::time_point last_byte;
};

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

size_t on_header(char* data, size_t size, size_t count, void* user) {
  auto* state = static_cast<TransferState*>(user);
  const std::string_view line(data, size * count);
  if (line.rfind("HTTP/", 0) == 0) {
    state->response.headers.clear();  // a new status line (after 100 Continue or a redirect)
    return size * count;
  }
  const auto colon = line.find(':');
  if (colon != std::string_view::npos) {
    std::string name = lower(std::string(line.substr(0, colon)));
    std::string_view value = line.substr(colon + 1);
    while (!value.empty() && (value.front() == ' ' || value.front() == '\t')) value.remove_prefix(1);
    while (!value.empty() && (value.back() == '\r' || value.back() == '\n' || value.back() == ' ')) value.remove_suffix(1);
    state->response.headers[name] = std::string(value);
  }
  return size * count;
}

size_t on_write(char* data, size_t size, size_t count, void* user) {
  auto* state = static_cast<TransferState*>(user);
  const size_t bytes = size * count;
  state->got_body_byte = true;
  state->last_byte = std::chrono::steady_clock::now();
  if (!state->status_known) {
    long code = 0;
    curl_easy_getinfo(state->easy, CURLINFO_RESPONSE_CODE, &code);
    state->response.status = static_cast<int>(code);
    state->status_known = true;
  }
  if (state->cancel->cancelled()) return 0;
  if (state->response.status >= 200 && state->response.status < 300) {
    if (!(*state->on_body)(state->response, std::string_view(data, bytes))) {
      state->aborted_by_receiver = true;
      return 0;
    }
    return bytes;
  }
  const size_t room = kErrorBodyCap - std::min(kErrorBodyCap, state->response.error_body.size());
  state->response.error_body.append(data, std::min(room, bytes));
  return bytes;
}

// Called by libcurl during the transfer; a non-zero return aborts it (barge-in).
int on_progress(void* user, curl_off_t, curl_off_t, curl_off_t, curl_off_t) {
  auto* state = static_cast<TransferState*>(user);
  return state->cancel->cancelled() ? 1 : 0;
}

class CurlTransport final : public HttpTransport {
 public:
  CurlTransport() { static CurlGlobal global; }

  Result<HttpResponse> post(const HttpRequest& request, const BodyCallback& on_body,
                            const CancelToken& cancel) override {
    std::unique_ptr<CurlSlot> slot = acquire();
    if (!slot->multi || !slot->easy) return make_error(ErrorCode::kInternal, "libcurl could not create a handle");
    auto result = run(*slot, request, on_body, cancel);
    release(std::move(slot));
    return result;
  }

 private:
  Result<HttpResponse> run(CurlSlot& slot, const HttpRequest& request, const BodyCallback& on_body,
                           const CancelToken& cancel) {
    CURL* easy = slot.easy;
    curl_easy_reset(easy);  // keeps live connections
    TransferState state;
    state.on_body = &on_body;
    state.cancel = &cancel;
    state.easy = easy;

    curl_slist* headers = nullptr;
    for (const auto& h : request.headers) headers = curl_slist_append(headers, h.c_str());
    headers = curl_slist_append(headers, "Expect:");  // no 100-continue round trip on large bodies

    curl_easy_setopt(easy, CURLOPT_URL, request.url.c_str());
    curl_easy_setopt(easy, CURLOPT_POST, 1L);
    curl_easy_setopt(easy, CURLOPT_POSTFIELDS, request.body.data());
    curl_easy_setopt(easy, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(request.body.size()));
    curl_easy_setopt(easy, CURLOPT_HTTPHEADER, headers);
    curl_easy_setopt(easy, CURLOPT_HEADERFUNCTION, on_header);
    curl_easy_setopt(easy, CURLOPT_HEADERDATA, &state);
    curl_easy_setopt(easy, CURLOPT_WRITEFUNCTION, on_write);
    curl_easy_setopt(easy, CURLOPT_WRITEDATA, &state);
    curl_easy_setopt(easy, CURLOPT_NOPROGRESS, 0L);
    curl_easy_setopt(easy, CURLOPT_XFERINFOFUNCTION, on_progress);
    curl_easy_setopt(easy, CURLOPT_XFERINFODATA, &state);
    curl_easy_setopt(easy, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(easy, CURLOPT_TCP_NODELAY, 1L);
    curl_easy_setopt(easy, CURLOPT_CONNECTTIMEOUT_MS, static_cast<long>(request.connect_timeout / kNanosPerMilli));
    curl_easy_setopt(easy, CURLOPT_TIMEOUT_MS, static_cast<long>(request.total_timeout / kNanosPerMilli));
    curl_easy_setopt(easy, CURLOPT_FOLLOWLOCATION, 0L);

    const auto start = std::chrono::steady_clock::now();
    const auto first_byte_deadline = start + std::chrono::nanoseconds(request.first_byte_timeout);
    const auto idle = std::chrono::nanoseconds(request.idle_timeout);

    curl_multi_add_handle(slot.multi, easy);
    std::optional<Error> failure;
    int running = 1;
    while (running > 0) {
      if (curl_multi_perform(slot.multi, &running) != CURLM_OK) {
        failure = make_error(ErrorCode::kInternal, "curl_multi_perform failed");
        break;
      }
      if (running == 0) break;
      if (cancel.cancelled()) {
        failure = make_error(ErrorCode::kCancelled, "the call was cancelled; the upstream transfer was aborted");
        break;
      }
      const auto now = std::chrono::steady_clock::now();
      if (!state.got_body_byte && now > first_byte_deadline) {
        failure = make_error(ErrorCode::kTimeout, "no answer within the first-token deadline");
        break;
      }
      if (state.got_body_byte && now - state.last_byte > idle) {
        failure = make_error(ErrorCode::kTimeout, "the stream went silent for longer than the idle timeout");
        break;
      }
      curl_multi_poll(slot.multi, nullptr, 0, 10, nullptr);
    }
    CURLcode code = CURLE_OK;
    if (!failure) {
      int left = 0;
      while (CURLMsg* msg = curl_multi_info_read(slot.multi, &left)) {
        if (msg->msg == CURLMSG_DONE && msg->easy_handle == easy) code = msg->data.result;
      }
    }
    curl_multi_remove_handle(slot.multi, easy);
    curl_slist_free_all(headers);
    if (failure) {
      if (failure->code == ErrorCode::kCancelled || failure->code == ErrorCode::kTimeout) {
        // Do not reuse a connection that still has an unread answer on it.
        forget_connection(slot);
      }
      return *failure;
    }

    if (!state.status_known) {
      long status = 0;
      curl_easy_getinfo(easy, CURLINFO_RESPONSE_CODE, &status);
      state.response.status = static_cast<int>(status);
    }
    switch (code) {
      case CURLE_OK:
        return std::move(state.response);
      case CURLE_WRITE_ERROR:
      case CURLE_ABORTED_BY_CALLBACK:
        forget_connection(slot);
        return make_error(ErrorCode::kCancelled, state.aborted_by_receiver ? "the receiver stopped the transfer"
                                                                            : "the call was cancelled; the upstream transfer was aborted");
      case CURLE_OPERATION_TIMEDOUT:
        forget_connection(slot);
        return make_error(ErrorCode::kTimeout, std::string("HTTP timeout: ") + curl_easy_strerror(code));
      default:
        forget_connection(slot);
        // A body cut by the peer after a 2xx still delivered what it had; the caller decides.
        if (state.status_known && (code == CURLE_PARTIAL_FILE || code == CURLE_RECV_ERROR || code == CURLE_GOT_NOTHING)) {
          return std::move(state.response);
        }
        return make_error(ErrorCode::kUnavailable, std::string("HTTP transfer failed: ") + curl_easy_strerror(code));
    }
  }

  static void forget_connection(CurlSlot& slot) {
    curl_easy_cleanup(slot.easy);
    curl_multi_cleanup(slot.multi);
    slot.easy = curl_easy_init();
    slot.multi = curl_multi_init();
  }

  std::unique_ptr<CurlSlot> acquire() {
    std::lock_guard lock(mutex_);
    if (pool_.empty()) return std::make_unique<CurlSlot>();
    auto slot = std::move(pool_.back());
    pool_.pop_back();
    return slot;
  }

  void release(std::unique_ptr<CurlSlot> slot) {
    std::lock_guard lock(mutex_);
    if (pool_.size() < 8 && slot->easy && slot->multi) pool_.push_back(std::move(slot));
  }

  std::mutex mutex_;
  std::vector<std::unique_ptr<CurlSlot>> pool_;
};

}  // namespace

std::shared_ptr<HttpTransport> make_curl_transport() { return std::make_shared<CurlTransport>(); }

}  // namespace nadine::llm
