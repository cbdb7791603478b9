#include <curl/curl.h>

#include <algorithm>
#include <cctype>
#include <mutex>

#include "nadine/tool_hub/http_client.h"

namespace nadine::tools {
namespace {

void global_init_once() {
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

struct Transfer {
  std::string body;
  std::map<std::string, std::string> headers;
  std::size_t cap = 0;
  bool over_cap = false;
};

std::size_t on_body(char* data, std::size_t size, std::size_t count, void* user) {
  auto* t = static_cast<Transfer*>(user);
  const std::size_t n = size * count;
  if (t->body.size() + n > t->cap) {
    t->over_cap = true;
    return 0;  // makes libcurl stop with CURLE_WRITE_ERROR
  }
  t->body.append(data, n);
  return n;
}

std::size_t on_header(char* data, std::size_t size, std::size_t count, void* user) {
  auto* t = static_cast<Transfer*>(user);
  const std::size_t n = size * count;
  std::string line(data, n);
  if (line.rfind("HTTP/", 0) == 0) {
    t->headers.clear();  // a new response (after a redirect or a 100): keep only the last one's
    return n;
  }
  const auto colon = line.find(':');
  if (colon == std::string::npos) return n;
  std::string name = line.substr(0, colon);
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::string value = line.substr(colon + 1);
  const auto first = value.find_first_not_of(" \t");
  const auto last = value.find_last_not_of(" \t\r\n");
  value = first == std::string::npos ? "" : value.substr(first, last - first + 1);
  t->headers[name] = value;
  return n;
}

class CurlHttpClient final : public HttpClient {
 public:
  explicit CurlHttpClient(CurlClientOptions options)
      : options_(std::move(options)), user_agent_(make_user_agent(options_)) {
    global_init_once();
  }

  std::string user_agent() const override { return user_agent_; }

  Result<HttpResponse> fetch(const HttpRequest& request) override {
    std::unique_ptr<CURL, void (*)(CURL*)> curl(curl_easy_init(), curl_easy_cleanup);
    if (!curl) return make_error(ErrorCode::kInternal, "curl_easy_init failed");
    CURL* h = curl.get();
    Transfer transfer;
    transfer.cap = options_.max_body_bytes;
    char error_text[CURL_ERROR_SIZE] = {0};

    const bool https = request.url.rfind("https://", 0) == 0;
    curl_easy_setopt(h, CURLOPT_URL, request.url.c_str());
    curl_easy_setopt(h, CURLOPT_ERRORBUFFER, error_text);
    curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(h, CURLOPT_USERAGENT, user_agent_.c_str());
    curl_easy_setopt(h, CURLOPT_ACCEPT_ENCODING, "gzip");
    curl_easy_setopt(h, CURLOPT_PROTOCOLS_STR, "http,https");
    // Redirects never downgrade: an https request may only be sent on to https.
    curl_easy_setopt(h, CURLOPT_REDIR_PROTOCOLS_STR, https ? "https" : "http,https");
    curl_easy_setopt(h, CURLOPT_FOLLOWLOCATION, 1L);
    curl_easy_setopt(h, CURLOPT_MAXREDIRS, options_.max_redirects);
    const long total = std::max(1L, request.timeout_ms);
    curl_easy_setopt(h, CURLOPT_TIMEOUT_MS, total);
    curl_easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS, std::min(total, options_.connect_timeout_ms));
    curl_easy_setopt(h, CURLOPT_MAXFILESIZE_LARGE, static_cast<curl_off_t>(options_.max_body_bytes));
    curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, on_body);
    curl_easy_setopt(h, CURLOPT_WRITEDATA, &transfer);
    curl_easy_setopt(h, CURLOPT_HEADERFUNCTION, on_header);
    curl_easy_setopt(h, CURLOPT_HEADERDATA, &transfer);

    curl_slist* header_list = nullptr;
    for (const auto& [name, value] : request.headers) {
      header_list = curl_slist_append(header_list, (name + ": " + value).c_str());
    }
    std::unique_ptr<curl_slist, void (*)(curl_slist*)> headers_guard(header_list, curl_slist_free_all);
    if (header_list) curl_easy_setopt(h, CURLOPT_HTTPHEADER, header_list);
    if (request.method == "POST") {
      curl_easy_setopt(h, CURLOPT_POST, 1L);
      curl_easy_setopt(h, CURLOPT_POSTFIELDS, request.body.c_str());
      curl_easy_setopt(h, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(request.body.size()));
    } else if (request.method != "GET") {
      curl_easy_setopt(h, CURLOPT_CUSTOMREQUEST, request.method.c_str());
    }

    const CURLcode code = curl_easy_perform(h);
    if (code != CURLE_OK) {
      const std::string detail = error_text[0] ? error_text : curl_easy_strerror(code);
      switch (code) {
        case CURLE_OPERATION_TIMEDOUT:
          return make_error(ErrorCode::kTimeout, detail);
        case CURLE_WRITE_ERROR:
        case CURLE_FILESIZE_EXCEEDED:
          if (transfer.over_cap || code == CURLE_FILESIZE_EXCEEDED)
            return make_error(ErrorCode::kMalformed,
                              "response body over the cap of " + std::to_string(options_.max_body_bytes) + " bytes");
          return make_error(ErrorCode::kIo, detail);
        case CURLE_TOO_MANY_REDIRECTS:
        case CURLE_UNSUPPORTED_PROTOCOL:
          return make_error(ErrorCode::kRejected, detail);
        case CURLE_BAD_CONTENT_ENCODING:
          return make_error(ErrorCode::kMalformed, detail);
        default:
          return make_error(ErrorCode::kUnavailable, detail);
      }
    }
    HttpResponse response;
    curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &response.status);
    char* effective = nullptr;
    curl_easy_getinfo(h, CURLINFO_EFFECTIVE_URL, &effective);
    if (effective) response.effective_url = effective;
    response.body = std::move(transfer.body);
    response.headers = std::move(transfer.headers);
    return response;
  }

 private:
  CurlClientOptions options_;
  std::string user_agent_;
};

}  // namespace

std::string make_user_agent(const CurlClientOptions& options) {
  const curl_version_info_data* info = curl_version_info(CURLVERSION_NOW);
  return "NadineToolService/" + options.product_version + " (" + options.contact + ") libcurl/" +
         (info && info->version ? info->version : "unknown");
}

std::unique_ptr<HttpClient> make_curl_client(const CurlClientOptions& options) {
  return std::make_unique<CurlHttpClient>(options);
}

std::string url_encode(const std::string& text) {
  static const char* const kHex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : text) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

std::string url_host(const std::string& url) {
  auto start = url.find("://");
  start = start == std::string::npos ? 0 : start + 3;
  auto end = url.find_first_of(":/?#", start);
  return url.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

}  // namespace nadine::tools
