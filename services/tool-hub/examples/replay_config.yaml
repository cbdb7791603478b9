# tool-hub pointed at nadine-replay-http on 127.0.0.1:18080 (see replay_map.yaml).
tools:
  online: true
  weather:
    geocoding_url: http://127.0.0.1:18080/_host/geocoding-api.open-meteo.com
    forecast_url: http://127.0.0.1:18080/_host/api.open-meteo.com
  wikipedia:
    rest_url: "http://127.0.0.1:18080/_host/{lang}.wikipedia.org/api/rest_v1"
    action_url: "http://127.0.0.1:18080/_host/{lang}.wikipedia.org/w/api.php"
  web_search:
    duckduckgo_url: http://127.0.0.1:18080/_host/api.duckduckgo.com
  news:
    gdelt_url: http://127.0.0.1:18080/_host/api.gdeltproject.org
    rss_feeds: [http://127.0.0.1:18080/_host/feeds.bbci.co.uk/news/rss.xml]
