#include "nadine/vision/vision_config.h"

namespace nadine::vision {

namespace {

Nanos read_ms(ConfigNode& node, const std::string& key, Nanos value, int min_ms, int max_ms) {
  int ms = static_cast<int>(value / kNanosPerMilli);
  node.get(key, ms, min_ms, max_ms);
  return millis(ms);
}

}  // namespace

VisionConfig read_vision_config(ConfigNode node) {
  VisionConfig c;
  node.get("camera_id", c.camera_id, -1, 65535);
  {
    ConfigNode n = node.child("detection");
    auto& d = c.detection;
    n.get_choice("detector", d.detector, {"haar", "lbp", "dlib_hog", "yunet"});
    n.get("cascade_path", d.cascade_path);
    n.get("yunet_model", d.yunet_model);
    if (d.detector == "yunet" && d.yunet_model.empty()) n.fail("yunet_model", "is required for detector yunet");
    n.get("scale_factor", d.scale_factor, 1.01, 2.0);
    n.get("min_neighbors", d.min_neighbors, 0, 50);
    n.get("min_face_px", d.min_face_px, 12, 2000);
    n.get("detect_width", d.detect_width, 0, 8192);
    if (d.detect_width != 0 && d.detect_width < 64) n.fail("detect_width", "must be 0 or at least 64");
    n.get("yunet_score", d.yunet_score, 0.05, 1.0);
    n.get("full_frame_hz", d.full_frame_hz, 0.1, 240);
    n.get_choice("contrast", d.contrast, {"clahe", "equalize", "none"});
    n.get_choice("verify", d.verify, {"dlib_hog", "none"});
    n.finish();
  }
  {
    ConfigNode n = node.child("tracking");
    auto& t = c.tracking;
    n.get("iou_match", t.iou_match, 0.01, 0.99);
    t.max_missed = read_ms(n, "max_missed_ms", t.max_missed, 0, 60000);
    n.get("confirm_hits", t.confirm_hits, 1, 100);
    n.get("box_smoothing", t.box_smoothing, 0.05, 1.0);
    n.finish();
  }
  {
    ConfigNode n = node.child("identity");
    auto& i = c.identity;
    n.get_choice("recognizer", i.recognizer, {"lbph", "sface"});
    n.get("sface_model", i.sface_model);
    if (i.recognizer == "sface") {
      if (i.sface_model.empty()) n.fail("sface_model", "is required for recognizer sface");
      if (c.detection.yunet_model.empty()) n.fail("recognizer", "sface needs detection.yunet_model for alignment");
    }
    n.get("threshold", i.threshold, 0, 10000);
    n.get("uncertain_threshold", i.uncertain_threshold, 0, 10000);
    n.get("identify_hz", i.identify_hz, 0.1, 120);
    n.get("vote_window", i.vote_window, 1, 100);
    n.get("votes_to_know", i.votes_to_know, 1, 100);
    if (i.votes_to_know > i.vote_window) n.fail("votes_to_know", "cannot exceed vote_window");
    n.get("disagreements_to_drop", i.disagreements_to_drop, 1, 1000);
    n.get("good_frames_to_enrol", i.good_frames_to_enrol, 1, 10000);
    n.get("samples_per_user", i.samples_per_user, 1, 100);
    n.get("refresh_interval_s", i.refresh_interval_s, 0, 86400);
    n.get("min_face_px", i.min_face_px, 12, 2000);
    n.get("min_sharpness", i.min_sharpness, 0, 100000);
    n.get("gallery_dir", i.gallery_dir);
    n.finish();
  }
  {
    ConfigNode n = node.child("expression");
    auto& e = c.expression;
    n.get("enabled", e.enabled);
    n.get("landmark_model", e.landmark_model);
    n.get("ferplus_model", e.ferplus_model);
    n.get("expression_hz", e.expression_hz, 0.1, 120);
    n.get("baseline_s", e.baseline_s, 0, 600);
    n.get("smoothing_s", e.smoothing_s, 0, 60);
    n.get("change_frames", e.change_frames, 1, 100);
    n.finish();
  }
  {
    ConfigNode n = node.child("people");
    auto& p = c.people;
    n.get("enabled", p.enabled);
    n.get("person_hz", p.person_hz, 0.05, 60);
    n.get("detect_width", p.detect_width, 64, 8192);
    n.finish();
  }
  {
    ConfigNode n = node.child("camera");
    auto& cam = c.camera;
    n.get("hfov_deg", cam.hfov_deg, 10, 170);
    n.get("vfov_deg", cam.vfov_deg, 0, 170);
    n.get("face_width_m", cam.face_width_m, 0.05, 0.5);
    n.finish();
  }
  {
    ConfigNode n = node.child("users");
    auto& u = c.users;
    n.get("enter_frames", u.enter_frames, 1, 1000);
    u.leave_after = read_ms(n, "leave_ms", u.leave_after, 0, 600000);
    n.get("move_deg", u.move_deg, 0.5, 180);
    n.get_choice("active_policy", u.active_policy, {"speaking", "facing", "closest"});
    n.get("speaker_match_deg", u.speaker_match_deg, 1, 90);
    u.voice_hold = read_ms(n, "voice_hold_ms", u.voice_hold, 0, 60000);
    n.finish();
  }
  node.finish();
  return c;
}

}  // namespace nadine::vision
