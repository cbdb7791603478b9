# Recorded answers for a demo of the four tools with no network:
#   nadine-replay-http --map services/tool-hub/examples/replay_map.yaml --dir ../shared/data/fixtures --port 18080
#   nadine tools call weather '{"location":"Enschede","days":2}' --direct --config services/tool-hub/examples/replay_config.yaml
routes:
  - host: geocoding-api.open-meteo.com
    path: /v1/search
    query: {name: Enschede}
    file: openmeteo_geocoding_enschede.json
  - host: geocoding-api.open-meteo.com
    path: /v1/search
    file: openmeteo_geocoding_empty.json
  - host: api.open-meteo.com
    path: /v1/forecast
    file: openmeteo_forecast_samara_current_daily_ms.json
  - host: en.wikipedia.org
    path: /api/rest_v1/page/summary/Tokyo
    file: wikipedia_rest_summary_tokyo.json
  - host: en.wikipedia.org
    path: /api/rest_v1/page/summary/Douglas_Adams
    file: wikipedia_rest_summary_douglas_adams_2017.json
  - host: en.wikipedia.org
    path: /w/api.php
    query: {gsrsearch: Doug Adams}
    file: wikipedia_action_query_disambiguation_douglas_adams.json
  - host: api.duckduckgo.com
    path: /
    query: {q: Rust programming language}
    file: duckduckgo_instant_answer_rust.json
  - host: api.gdeltproject.org
    path: /api/v2/doc/doc
    query: {query: vizhinjam sourcelang:english}
    file: gdelt_doc_artlist_vizhinjam_2024.json
  - host: api.gdeltproject.org
    path: /api/v2/doc/doc
    status: 429
    file: gdelt_doc_429_rate_limited_body.txt
  - host: feeds.bbci.co.uk
    path: /news/rss.xml
    file: bbc_news_world_rss_2026-01-19.xml
