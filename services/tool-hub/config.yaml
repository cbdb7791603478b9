# tool-hub: the tools the agent may call. Every backend is off by default (each tool answers
# error "offline" at once); turn one on with one key, or all keyless ones with `online: true`.
tools:
  listen: 127.0.0.1:50052          # gRPC address serving nadine.tools.v1.Tools
  online: false                    # true: weather, wikipedia, web_search (DuckDuckGo), news all on
  contact: "https://github.com/nadine-robot/nadine; nadine-robot@example.org"  # in the User-Agent
  connect_timeout_ms: 2000
  max_body_bytes: 2097152          # responses over this are refused
  max_redirects: 3
  cache_entries: 256               # responses kept (per canonical request, TTL per backend)
  weather:
    enabled: false                 # Open-Meteo: non-commercial use only (see README)
    provider: open-meteo           # open-meteo | met-norway (forecast; geocoding stays Open-Meteo)
    geocoding_url: https://geocoding-api.open-meteo.com
    forecast_url: https://api.open-meteo.com
    metno_url: https://api.met.no
    default_days: 3                # when the model sends no `days` (1-7)
    timeout_ms: 4000               # the whole tool call
    cache_ttl_s: 900
    requests_per_minute: 60        # terms allow 600
  wikipedia:
    enabled: false
    rest_url: "https://{lang}.wikipedia.org/api/rest_v1"
    action_url: "https://{lang}.wikipedia.org/w/api.php"
    default_lang: en
    timeout_ms: 4000
    cache_ttl_s: 3600
    requests_per_second: 5
  web_search:
    enabled: false                 # DuckDuckGo Instant Answer (facts only) when nothing better is set
    searxng_url: ""                # private SearXNG with formats [html, json]; env NADINE_SEARXNG_URL
    brave_url: https://api.search.brave.com
    brave_api_key: ""              # env BRAVE_API_KEY
    duckduckgo_url: https://api.duckduckgo.com
    app_name: nadine_robot
    timeout_ms: 4000
    cache_ttl_s: 600
  news:
    enabled: false                 # GDELT DOC 2.0 + RSS feeds
    gdelt_url: https://api.gdeltproject.org
    gdelt: true
    gdelt_min_interval_s: 5        # GDELT asks for one request every 5 s
    rss_feeds: [https://feeds.bbci.co.uk/news/rss.xml]
    newsapi_url: https://newsapi.org
    newsapi_key: ""                # env NEWSAPI_KEY (free plan: development only)
    newsapi_country: us
    timeout_ms: 4000
    cache_ttl_s: 900
