#include "nadine/vision/face_gallery.h"

#include <filesystem>
#include <iostream>

#include "nadine/vision/identity_resolver.h"
#include "test_images.h"

using namespace nadine;
using namespace nadine::vision;
using namespace nadine::vision::test;

namespace {

struct Person {
  std::string name;
  cv::Mat image;
};

// The most confident detected face of an image (the cascade's most-voted box).
std::optional<FaceDetection> best_face(FaceDetector& detector, const cv::Mat& image) {
  std::optional<FaceDetection> best;
  for (auto& d : detector.detect(image)) {
    if (!best || d.score > best->score) best = d;
  }
  return best;
}

std::unique_ptr<FaceDetector> default_detector() {
  auto d = make_face_detector(DetectionConfig{});
  REQUIRE(d.ok());
  return std::move(d.value());
}

std::unique_ptr<FaceGallery> memory_gallery() {
  IdentityConfig config;
  config.gallery_dir = "";
  auto g = FaceGallery::create(config);
  REQUIRE(g.ok());
  return std::move(g.value());
}

// Every face of the dlib example set (different people from the two enrolled ones), prepared.
std::vector<cv::Mat> other_people(const FaceGallery& gallery) {
  std::vector<cv::Mat> out;
  for (const char* xml : {"testing.xml", "training.xml"}) {
    for (const auto& labelled : read_dlib_boxes(xml)) {
      const cv::Mat image = load_image(kDlibFaces + labelled.file);
      for (const auto& box : labelled.faces) {
        FaceDetection d;
        d.box = box;
        auto prepared = gallery.prepare(image, d);
        if (prepared) out.push_back(*prepared);
      }
    }
  }
  const cv::Mat messi = load_image(kOpencvData + "messi5.jpg");
  FaceDetection m;
  m.box = BoxPx{244, 62, 85, 85};
  out.push_back(*gallery.prepare(messi, m));
  return out;
}

}  // namespace

TEST_CASE("a person enrolled from one image is re-identified under shifts, scale, brightness and small rotations") {
  auto detector = default_detector();
  auto gallery = memory_gallery();
  const std::vector<Person> enrolled = {{"astronaut", load_image(kAstronaut)},
                                        {"tom", load_image(kDlibFaces + "Tom_Cruise_avp_2014_4.jpg")}};
  std::map<std::string, std::string> id_of;
  for (const auto& person : enrolled) {
    auto face = best_face(*detector, person.image);
    REQUIRE(face.has_value());
    auto crop = gallery->prepare(person.image, *face);
    REQUIRE(crop.ok());
    auto id = gallery->enrol({*crop});
    REQUIRE(id.ok());
    id_of[person.name] = *id;
  }
  CHECK(id_of["astronaut"] == "u-1");
  CHECK(id_of["tom"] == "u-2");

  struct Variant {
    const char* what;
    double scale, angle, dx, dy, beta;
  };
  const std::vector<Variant> variants = {
      {"shift left-up", 1.0, 0, -60, -40, 0}, {"shift right-down", 1.0, 0, 70, 50, 0},
      {"smaller", 0.8, 0, 0, 0, 0},           {"larger", 1.25, 0, 0, 0, 0},
      {"darker", 1.0, 0, 0, 0, -50},          {"brighter", 1.0, 0, 0, 0, 50},
      {"rotated +6", 1.0, 6, 0, 0, 0},        {"rotated -6", 1.0, -6, 0, 0, 0},
      {"all at once", 0.9, 4, 30, -20, 30},
  };
  double worst_genuine = 0;
  for (const auto& person : enrolled) {
    for (const auto& v : variants) {
      INFO(person.name << " " << v.what);
      const cv::Mat image =
          transformed(person.image, cv::Size(person.image.cols + 160, person.image.rows + 120), v.scale, v.angle, v.dx,
                      v.dy, v.beta);
      auto face = best_face(*detector, image);
      REQUIRE(face.has_value());
      const GalleryMatch match = gallery->identify(*gallery->prepare(image, *face));
      worst_genuine = std::max(worst_genuine, match.score);
      CHECK(match.user_id == id_of[person.name]);
      CHECK(match.known);
    }
  }
  double best_impostor = 1e9;
  int impostors_known = 0;
  const auto others = other_people(*gallery);
  CHECK(others.size() == 44);
  for (const auto& crop : others) {
    const GalleryMatch match = gallery->identify(crop);
    best_impostor = std::min(best_impostor, match.score);
    if (match.known) ++impostors_known;
  }
  std::cout << "LBPH calibration: worst genuine distance " << worst_genuine << ", closest impostor " << best_impostor
            << ", threshold " << gallery->threshold() << "\n";
  CHECK(impostors_known == 0);
  // Not even near misses: other people stay clear of the uncertain band.
  CHECK(best_impostor > gallery->uncertain_threshold());
}

TEST_CASE("the gallery persists users, samples and names, and forget removes every trace") {
  const std::string dir = fresh_dir("gallery");
  IdentityConfig config;
  config.gallery_dir = dir;
  auto detector = default_detector();
  const cv::Mat astronaut = load_image(kAstronaut);
  const cv::Mat tom = load_image(kDlibFaces + "Tom_Cruise_avp_2014_4.jpg");
  cv::Mat astronaut_crop, tom_crop;
  std::string astronaut_id, tom_id;
  {
    auto gallery = FaceGallery::create(config);
    REQUIRE(gallery.ok());
    astronaut_crop = *(*gallery)->prepare(astronaut, *best_face(*detector, astronaut));
    tom_crop = *(*gallery)->prepare(tom, *best_face(*detector, tom));
    astronaut_id = *(*gallery)->enrol({astronaut_crop});
    tom_id = *(*gallery)->enrol({tom_crop});
    REQUIRE((*gallery)->add_sample(astronaut_id, transformed(astronaut_crop, astronaut_crop.size(), 1.0, 3, 0, 0)).ok());
    REQUIRE((*gallery)->set_name(tom_id, "Tom").ok());
    CHECK((*gallery)->sample_count(astronaut_id) == 2);
  }
  {
    auto reopened = FaceGallery::create(config);
    REQUIRE(reopened.ok());
    auto& g = **reopened;
    CHECK(g.users() == std::vector<std::string>{astronaut_id, tom_id});
    CHECK(g.sample_count(astronaut_id) == 2);
    CHECK(g.name_of(tom_id) == "Tom");
    CHECK(g.identify(tom_crop).user_id == tom_id);
    CHECK(g.identify(astronaut_crop).user_id == astronaut_id);

    REQUIRE(g.forget(astronaut_id).ok());
    CHECK(!g.has_user(astronaut_id));
    CHECK(!std::filesystem::exists(std::filesystem::path(dir) / "lbph" / astronaut_id));
    CHECK(g.identify(astronaut_crop).user_id != astronaut_id);
    CHECK(!g.forget(astronaut_id).ok());
    // New ids never reuse a forgotten one.
    auto next = g.enrol({astronaut_crop});
    REQUIRE(next.ok());
    CHECK(*next == "u-3");
  }
  {
    auto reopened = FaceGallery::create(config);
    REQUIRE(reopened.ok());
    CHECK((*reopened)->users() == std::vector<std::string>{tom_id, "u-3"});
  }
}

TEST_CASE("samples are refreshed up to the limit, keeping the enrolment sample") {
  IdentityConfig config;
  config.gallery_dir = "";
  config.samples_per_user = 3;
  auto gallery = FaceGallery::create(config);
  REQUIRE(gallery.ok());
  auto detector = default_detector();
  const cv::Mat astronaut = load_image(kAstronaut);
  const cv::Mat crop = *(*gallery)->prepare(astronaut, *best_face(*detector, astronaut));
  const std::string id = *(*gallery)->enrol({crop});
  for (int i = 1; i <= 5; ++i) {
    REQUIRE((*gallery)->add_sample(id, transformed(crop, crop.size(), 1.0, i, 0, 0)).ok());
    CHECK((*gallery)->sample_count(id) == std::min<std::size_t>(3, 1 + static_cast<std::size_t>(i)));
  }
  // The untouched enrolment crop still matches exactly (distance 0): it was never replaced.
  CHECK((*gallery)->identify(crop).score == Approx(0.0).margin(1e-6));
  CHECK(!(*gallery)->add_sample("u-99", crop).ok());
}

TEST_CASE("a gallery from another recogniser version is refused, not mixed in") {
  const std::string dir = fresh_dir("gallery_version");
  std::filesystem::create_directories(std::filesystem::path(dir) / "lbph");
  {
    cv::FileStorage out((std::filesystem::path(dir) / "lbph" / "gallery.yml").string(), cv::FileStorage::WRITE);
    out << "recognizer" << "lbph" << "version" << "opencv-3.4 LBPH something else";
  }
  IdentityConfig config;
  config.gallery_dir = dir;
  auto gallery = FaceGallery::create(config);
  REQUIRE(!gallery.ok());
  CHECK(gallery.error().code == ErrorCode::kMalformed);
  IdentityConfig sface;
  sface.recognizer = "sface";
  sface.sface_model = "/nonexistent/sface.onnx";
  CHECK(FaceGallery::create(sface).error().code == ErrorCode::kNotFound);
}

TEST_CASE("an unknown face is enrolled once after enough good frames, and then known") {
  auto detector = default_detector();
  auto gallery = memory_gallery();
  IdentityConfig config;
  config.gallery_dir = "";
  IdentityResolver resolver(config, *gallery);
  const cv::Mat astronaut = load_image(kAstronaut);
  const auto face = *best_face(*detector, astronaut);
  const cv::Mat crop = *gallery->prepare(astronaut, face);
  CropQuality quality{face.box.width, sharpness_of(crop), true};
  REQUIRE(resolver.is_good(quality));
  int enrolled_at = -1;
  for (int i = 0; i < config.good_frames_to_enrol + 5; ++i) {
    const TrackIdentity id = resolver.observe(7, crop, quality, millis(100) * i);
    if (id.newly_enrolled) {
      CHECK(enrolled_at == -1);
      enrolled_at = i;
    }
    if (i < config.good_frames_to_enrol - 1) CHECK(id.user_id.empty());
    else CHECK(id.user_id == "u-1");
  }
  CHECK(enrolled_at == config.good_frames_to_enrol - 1);
  CHECK(resolver.enrolments() == 1);
  CHECK(gallery->users().size() == 1);

  // A new track of the same person is recognised after votes_to_know frames, not enrolled again.
  for (int i = 0; i < config.vote_window; ++i) {
    const TrackIdentity id = resolver.observe(8, crop, quality, millis(2000) + millis(100) * i);
    if (i + 1 >= config.votes_to_know) CHECK(id.user_id == "u-1");
    else CHECK(id.user_id.empty());
  }
  CHECK(resolver.enrolments() == 1);

  // Poor frames do not count: too small.
  CropQuality small = quality;
  small.face_width_px = 20;
  CHECK(!resolver.is_good(small));

  // Forget: the user goes, and the tracks that showed them never re-enrol them.
  REQUIRE(resolver.forget("u-1").ok());
  for (int i = 0; i < 2 * config.good_frames_to_enrol; ++i) {
    CHECK(resolver.observe(8, crop, quality, millis(5000) + millis(100) * i).user_id.empty());
  }
  CHECK(gallery->users().empty());
}

TEST_CASE("a track that loses its identity is never enrolled as a second user; a new track is") {
  // Seen on Megamind.avi before: a small face drifted out of its own samples' reach, its track
  // dropped the identity and then enrolled the same face again as another user.
  IdentityConfig config;
  config.gallery_dir = "";
  auto gallery = FaceGallery::create(config);
  REQUIRE(gallery.ok());
  IdentityResolver resolver(config, **gallery);
  auto detector = default_detector();
  const cv::Mat astronaut = load_image(kAstronaut);
  const cv::Mat tom = load_image(kDlibFaces + "Tom_Cruise_avp_2014_4.jpg");
  const auto a_face = *best_face(*detector, astronaut);
  const auto t_face = *best_face(*detector, tom);
  const cv::Mat a_crop = *(*gallery)->prepare(astronaut, a_face);
  const cv::Mat t_crop = *(*gallery)->prepare(tom, t_face);
  const CropQuality a_quality{a_face.box.width, sharpness_of(a_crop), true};
  const CropQuality t_quality{t_face.box.width, sharpness_of(t_crop), true};
  Nanos now = 0;
  for (int i = 0; i < config.good_frames_to_enrol; ++i, now += millis(100)) resolver.observe(1, a_crop, a_quality, now);
  REQUIRE(resolver.current(1).user_id == "u-1");
  // The same track now shows a face that matches nobody, long enough to drop u-1 and to enrol.
  const int frames = config.disagreements_to_drop + 3 * config.good_frames_to_enrol;
  for (int i = 0; i < frames; ++i, now += millis(100)) {
    CHECK(!resolver.observe(1, t_crop, t_quality, now).newly_enrolled);
  }
  CHECK(resolver.current(1).user_id.empty());
  CHECK((*gallery)->users().size() == 1);
  // It can still be recognised again as the user it was.
  for (int i = 0; i < config.votes_to_know; ++i, now += millis(100)) resolver.observe(1, a_crop, a_quality, now);
  CHECK(resolver.current(1).user_id == "u-1");
  // A new track with that face is a new person and is enrolled.
  bool enrolled = false;
  for (int i = 0; i < config.good_frames_to_enrol; ++i, now += millis(100)) {
    enrolled = enrolled || resolver.observe(2, t_crop, t_quality, now).newly_enrolled;
  }
  CHECK(enrolled);
  CHECK(resolver.current(2).user_id == "u-2");
}
