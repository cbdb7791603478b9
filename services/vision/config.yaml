# The vision service's section of configs/default.yaml (keys documented in services/vision/README.md).
vision:
  camera_id: -1              # process frames of this camera only (-1 = every camera)
  detection:
    detector: haar           # haar | lbp | dlib_hog | yunet
    cascade_path: ""         # "" = Debian's haarcascade_frontalface_default.xml / lbpcascade_frontalface.xml
    yunet_model: ""          # face_detection_yunet_2022mar.onnx; setting it selects YuNet
    scale_factor: 1.1
    min_neighbors: 3
    min_face_px: 36
    detect_width: 480
    yunet_score: 0.9
    full_frame_hz: 5         # full-frame searches per second; other frames search near the tracks
    contrast: clahe          # clahe | equalize | none (global equalisation misses faces on flat backgrounds)
    verify: dlib_hog         # dlib_hog | none: a cascade's new face must also be found by dlib's HOG detector
  tracking:
    iou_match: 0.25
    max_missed_ms: 1000
    confirm_hits: 2
    box_smoothing: 0.5
  identity:
    recognizer: lbph         # lbph | sface
    sface_model: ""          # face_recognition_sface_2021dec.onnx (needs detection.yunet_model)
    threshold: 0             # 0 = backend default (LBPH distance 85, SFace cosine 0.363)
    uncertain_threshold: 0   # 0 = backend default (LBPH 95, SFace 0.30)
    identify_hz: 10
    vote_window: 5
    votes_to_know: 3
    disagreements_to_drop: 5
    good_frames_to_enrol: 10
    samples_per_user: 8
    refresh_interval_s: 20
    min_face_px: 64
    min_sharpness: 20
    gallery_dir: vision/gallery  # relative to robot.data_dir; "" = memory only
  expression:
    enabled: true
    landmark_model: /usr/share/dlib/shape_predictor_68_face_landmarks.dat
    ferplus_model: ""        # emotion-ferplus-8.onnx; setting it replaces the landmark rules
    expression_hz: 5
    baseline_s: 2.5
    smoothing_s: 0.5
    change_frames: 3
  people:
    enabled: true
    person_hz: 2
    detect_width: 320
  camera:
    hfov_deg: 60
    vfov_deg: 0
    face_width_m: 0.15
  users:
    enter_frames: 3
    leave_ms: 3000
    move_deg: 10
    active_policy: speaking  # speaking | facing | closest
    speaker_match_deg: 15
    voice_hold_ms: 2000
