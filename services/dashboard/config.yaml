# dashboard: the robot's state in a browser (see services/dashboard/README.md). Every key is
# optional; these are the defaults.
dashboard:
  listen: 127.0.0.1:8080        # loopback host:port of the page, /api/state and /events; port 0 = any free port
  max_chat_lines: 200           # conversation entries kept
  max_mood_points: 600          # mood samples kept for the plot (at mood_sample_ms: 2.5 min)
  mood_sample_ms: 250           # at most one mood sample per interval
  max_events: 1000              # incremental events kept for SSE clients that lag (then: a fresh snapshot)
  face_event_ms: 33             # face channel events at most this often (~30 Hz)
  rate_window_ms: 5000          # sliding window of the topic rates
  max_rate_samples: 2000        # arrival stamps kept per topic
  heartbeat_timeout_ms: 2000    # a service silent for this long is shown down
  max_users: 64                 # people remembered (absent ones are dropped first)
  health_period_ms: 1000        # period of the health/topic-rate event
  max_retrieved_chars: 8000     # a longer retrieved_json is cut (and shown as text)
