// The spec's equations one by one, against its worked examples (specs/affect-model.md §13).
#include "nadine/affect/affect_model.h"

#include <cmath>
#include <random>

#include "affect_test_util.h"

using namespace nadine::affect;
using nadine::affect::test::check_pad;
using nadine::affect::test::example_host;

TEST_CASE("Example 1: stability mode gives the nervous host a moderate Exuberant default mood") {
  const Pad m0 = default_mood(example_host(), NeuroticismMode::kStability);
  check_pad(m0, {0.164, 0.507, 0.152});
  CHECK(norm(m0) == Approx(0.554120).margin(1e-6));
  CHECK(display_label(m0) == "moderate Exuberant");
}

TEST_CASE("Example 1: alma_literal mode gives the nervous host a slightly Relaxed default mood") {
  const Pad m0 = default_mood(example_host(), NeuroticismMode::kAlmaLiteral);
  check_pad(m0, {0.392, -0.177, 0.152});
  CHECK(norm(m0) == Approx(0.456177).margin(1e-6));
  CHECK(display_label(m0) == "slightly Relaxed");
}

TEST_CASE("Default mood is clamped to the cube for extreme personalities") {
  const Pad m0 = default_mood(Personality{1, 1, 1, -1, 1}, NeuroticismMode::kStability);
  CHECK(m0[kD] == 1.0);  // 0.25 + 0.17 + 0.60 + 0.32 = 1.34 before the clamp
  CHECK(nadine::affect::test::in_cube(m0));
}

TEST_CASE("Questionnaire scores convert to traits") {
  CHECK(trait_from_score(1.0, PersonalityScale::kLikert5) == -1.0);
  CHECK(trait_from_score(3.0, PersonalityScale::kLikert5) == 0.0);
  CHECK(trait_from_score(4.0, PersonalityScale::kLikert5) == 0.5);
  CHECK(trait_from_score(0.0, PersonalityScale::kUnit) == -1.0);
  CHECK(trait_from_score(0.75, PersonalityScale::kUnit) == 0.5);
  CHECK(trait_from_score(-0.3, PersonalityScale::kOcean) == -0.3);
}

TEST_CASE("Emotion PAD tables follow the spec") {
  check_pad(emotion_pad(EmotionLabel::kHappiness, PadTable::kEkmanRm77), {0.76, 0.48, 0.35}, 0);
  check_pad(emotion_pad(EmotionLabel::kHappiness, PadTable::kAlmaOcc), {0.40, 0.20, 0.10}, 0);
  check_pad(emotion_pad(EmotionLabel::kSadness, PadTable::kEkmanRm77), {-0.63, -0.27, -0.33}, 0);
  check_pad(emotion_pad(EmotionLabel::kSadness, PadTable::kAlmaOcc), {-0.40, -0.20, -0.50}, 0);
  check_pad(emotion_pad(EmotionLabel::kDisgust, PadTable::kEkmanRm77), {-0.60, 0.35, 0.11}, 0);
  check_pad(emotion_pad(EmotionLabel::kDisgust, PadTable::kAlmaOcc), {-0.40, 0.20, 0.10}, 0);
  for (PadTable table : {PadTable::kEkmanRm77, PadTable::kAlmaOcc}) {
    check_pad(emotion_pad(EmotionLabel::kAnger, table), {-0.51, 0.59, 0.25}, 0);
    check_pad(emotion_pad(EmotionLabel::kFear, table), {-0.64, 0.60, -0.43}, 0);
    check_pad(emotion_pad(EmotionLabel::kSurprise, table), {0.40, 0.67, -0.13}, 0);
    check_pad(emotion_pad(EmotionLabel::kNeutral, table), {0, 0, 0}, 0);
  }
}

TEST_CASE("Example 2: the A-dominant default mood gives temporary neuroticism") {
  const Pad m0 = default_mood(example_host(), NeuroticismMode::kStability);
  const Personality moody = moody_traits(m0, NeuroticismMode::kStability);
  CHECK(moody.n == Approx(0.17791).margin(1e-9));
  CHECK(moody.o == 0.0);
  CHECK(moody.c == 0.0);
  CHECK(moody.e == 0.0);
  CHECK(moody.a == 0.0);
  CHECK(moody_traits(m0, NeuroticismMode::kAlmaLiteral).n == Approx(-0.17791).margin(1e-9));
}

TEST_CASE("Moody traits are zero without a strictly dominant axis") {
  const Personality moody = moody_traits({0.4, -0.4, 0.1}, NeuroticismMode::kStability);
  CHECK(moody == Personality{});
}

TEST_CASE("Moody traits of a P- and a D-dominant mood") {
  const Personality p = moody_traits({-0.5, 0.4, 0.3}, NeuroticismMode::kStability);
  CHECK(p.c == Approx(0.25 * -0.5 + 0.19 * 0.3));
  CHECK(p.a == Approx(0.74 * -0.5 + 0.13 * 0.4 - 0.18 * 0.3));
  CHECK(p.o == 0.0);
  CHECK(p.n == 0.0);
  const Personality d = moody_traits({0.1, 0.2, -0.6}, NeuroticismMode::kStability);
  CHECK(d.o == Approx(0.16 * 0.1 + 0.24 * 0.2 + 0.46 * -0.6));
  CHECK(d.e == Approx(0.29 * 0.1 + 0.59 * -0.6));
  CHECK(d.c == 0.0);
}

TEST_CASE("Example 2: anger 0.8 for the nervous host is modulated to 0.867582 with baseline 0.04") {
  const ModelSettings s;
  const Personality t = example_host();
  const Pad m0 = default_mood(t, s.neuroticism_mode);
  CHECK(personality_influence(t, EmotionLabel::kAnger, s.kappa) == Approx(0.04).margin(1e-12));
  CHECK(personality_baseline(t, EmotionLabel::kAnger, s) == Approx(0.04).margin(1e-12));
  CHECK(modulate(0.8, EmotionLabel::kAnger, m0, m0, t, s) == Approx(0.867582).margin(1e-6));
  ModelSettings alma = s;
  alma.modulation = ModulationMode::kAlma;
  CHECK(modulate(0.8, EmotionLabel::kAnger, m0, m0, t, alma) == Approx(0.867582).margin(1e-6));
}

TEST_CASE("Section 4 example: a hostile mood damps happiness and amplifies anger in alma_congruent mode") {
  const Personality t = example_host();
  const Pad hostile{-0.5, 0.4, 0.3};
  ModelSettings s;  // alma_congruent by default
  const Pad m0 = default_mood(t, s.neuroticism_mode);
  CHECK(modulate(0.6, EmotionLabel::kHappiness, hostile, m0, t, s) == Approx(0.503097).margin(1e-6));
  CHECK(modulate(0.6, EmotionLabel::kAnger, hostile, m0, t, s) == Approx(0.819578).margin(1e-6));
  s.modulation = ModulationMode::kAlma;
  CHECK(modulate(0.6, EmotionLabel::kHappiness, hostile, m0, t, s) == Approx(0.660000).margin(1e-6));
  CHECK(modulate(0.6, EmotionLabel::kAnger, hostile, m0, t, s) == Approx(0.698400).margin(1e-6));
}

TEST_CASE("Congruence mode adds the default-mood and mood projections") {
  ModelSettings s;
  s.modulation = ModulationMode::kCongruence;
  const Pad m0{0.1, 0.2, 0.3};
  const Pad m{-0.5, 0.4, 0.3};
  const Pad e = emotion_pad(EmotionLabel::kAnger, s.pad_table);
  const double length = norm(e);
  const double expected = 0.5 + 0.25 * (e[0] * m0[0] + e[1] * m0[1] + e[2] * m0[2]) / length +
                          0.25 * (e[0] * m[0] + e[1] * m[1] + e[2] * m[2]) / length;
  CHECK(modulate(0.5, EmotionLabel::kAnger, m, m0, Personality{}, s) == Approx(expected).margin(1e-12));
  s.modulation = ModulationMode::kNone;
  CHECK(modulate(1.5, EmotionLabel::kAnger, m, m0, example_host(), s) == 1.0);
  CHECK(modulate(0.3, EmotionLabel::kAnger, m, m0, example_host(), s) == 0.3);
}

TEST_CASE("Modulation floors at the personality plus mood baseline and caps at 1") {
  ModelSettings s;
  s.modulation = ModulationMode::kAlma;
  const Personality angry{0, 0, 0, -1, 1};  // PI(anger) = 0.4
  const Pad origin{0, 0, 0};
  CHECK(modulate(0.0, EmotionLabel::kAnger, origin, origin, angry, s) == Approx(0.4));
  CHECK(modulate(0.9, EmotionLabel::kAnger, origin, origin, angry, s) == 1.0);
}

TEST_CASE("Property 3: anger in an A-dominant mood with P < 0 < A is amplified in stability mode") {
  const Personality t = example_host();
  const Pad mood{-0.2, 0.6, 0.1};
  for (ModulationMode mode : {ModulationMode::kAlma, ModulationMode::kAlmaCongruent}) {
    ModelSettings s;
    s.modulation = mode;
    const Pad m0 = default_mood(t, s.neuroticism_mode);
    const double plain = 0.5 * (1.0 + personality_influence(t, EmotionLabel::kAnger, s.kappa));
    CHECK(modulate(0.5, EmotionLabel::kAnger, mood, m0, t, s) > plain);
  }
}

TEST_CASE("Property 4: in alma mode no hostile mood damps happiness") {
  ModelSettings s;
  s.modulation = ModulationMode::kAlma;
  const Personality t = example_host();
  const Pad origin{0, 0, 0};
  const double calm = modulate(0.6, EmotionLabel::kHappiness, origin, origin, t, s);
  bool some_amplified = false;
  for (double p = -0.95; p < 0; p += 0.1) {
    for (double a = 0.05; a < 1; a += 0.1) {
      for (double d = 0.05; d < 1; d += 0.1) {
        const double hostile = modulate(0.6, EmotionLabel::kHappiness, {p, a, d}, origin, t, s);
        CHECK(hostile >= calm);
        some_amplified = some_amplified || hostile > calm;  // the D-dominant ones (pitfall 4)
      }
    }
  }
  CHECK(some_amplified);
}

TEST_CASE("Property 4: in alma_congruent mode a hostile mood damps happiness and amplifies anger") {
  const ModelSettings s;
  std::mt19937 rng(7);
  // Clearly hostile, unpleasantness dominant: P in [-1, -0.4], 0 < A, D < |P|.
  std::uniform_real_distribution<double> pleasure(-1.0, -0.4), share(0.05, 0.98);
  for (const Personality& t : {Personality{}, example_host(), Personality{0.4, 0.3, 0.6, 0.5, -0.2}}) {
    const Pad m0 = default_mood(t, s.neuroticism_mode);
    const double happy_at_rest = modulate(0.6, EmotionLabel::kHappiness, m0, m0, t, s);
    const double angry_at_rest = modulate(0.6, EmotionLabel::kAnger, m0, m0, t, s);
    for (int i = 0; i < 200; ++i) {
      const double p = pleasure(rng);
      const Pad hostile{p, -p * share(rng), -p * share(rng)};
      INFO("mood " << hostile[0] << " " << hostile[1] << " " << hostile[2]);
      CHECK(modulate(0.6, EmotionLabel::kHappiness, hostile, m0, t, s) < happy_at_rest);
      CHECK(modulate(0.6, EmotionLabel::kAnger, hostile, m0, t, s) > angry_at_rest);
    }
  }
}

TEST_CASE("Example 3: the decay table for I0 = 0.6, b = 0.1, n = 40") {
  ModelSettings s;
  REQUIRE(s.decay_calls() == 40);
  const int x_end = decay_end_call(0.6, 0.1, s);
  REQUIRE(x_end == 20);
  const int calls[] = {1, 2, 5, 10, 15, 19, 20, 21};
  struct Row {
    DecayFn fn;
    double values[8];
  };
  const Row rows[] = {
      {DecayFn::kLinear, {0.575000, 0.550000, 0.475000, 0.350000, 0.225000, 0.125000, 0.100000, 0.100000}},
      {DecayFn::kExponential,
       {0.479379, 0.387856, 0.225743, 0.131623, 0.107953, 0.102636, 0.102000, 0.100000}},
      {DecayFn::kTanh, {0.596654, 0.594507, 0.576287, 0.411230, 0.159601, 0.108993, 0.105493, 0.100000}},
  };
  for (const Row& row : rows) {
    s.decay_fn = row.fn;
    for (int i = 0; i < 8; ++i) {
      INFO(to_string(row.fn) << " k=" << calls[i]);
      CHECK(decayed_intensity(0.6, 0.1, x_end, calls[i], s) == Approx(row.values[i]).margin(1e-6));
    }
  }
  // The hand checks of the spec.
  s.decay_fn = DecayFn::kExponential;
  CHECK(decayed_intensity(0.6, 0.1, 20, 1, s) == Approx(0.1 + 0.5 * std::pow(0.004, 1.0 / 20)).margin(1e-12));
  CHECK(decayed_intensity(0.6, 0.1, 20, 20, s) == Approx(0.1 + 0.004 * 0.5).margin(1e-12));
  s.decay_fn = DecayFn::kTanh;
  CHECK(decayed_intensity(0.6, 0.1, 20, 1, s) == Approx(0.1 + 0.25 * (1 + std::tanh(2.5))).margin(1e-12));
}

TEST_CASE("Property 7: an entry becomes inactive at call xEnd + 1 (exponential, tanh) or no later (linear)") {
  ModelSettings s;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> initial(0.05, 1.0), fraction(0.0, 0.9);
  for (DecayFn fn : {DecayFn::kLinear, DecayFn::kExponential, DecayFn::kTanh}) {
    s.decay_fn = fn;
    for (int trial = 0; trial < 200; ++trial) {
      const double i0 = initial(rng);
      const double b = i0 * fraction(rng);
      const int x_end = decay_end_call(i0, b, s);
      int first_inactive = -1;
      for (int k = 1; k <= x_end + 1; ++k) {
        const double value = decayed_intensity(i0, b, x_end, k, s);
        CHECK(value >= b);
        CHECK(value <= i0);
        if (first_inactive < 0 && !(value - b > s.eps_active)) first_inactive = k;
      }
      INFO(to_string(fn) << " I0=" << i0 << " b=" << b << " xEnd=" << x_end);
      if (fn == DecayFn::kLinear) {
        CHECK(first_inactive >= 1);
        CHECK(first_inactive <= x_end + 1);
      } else {
        CHECK(first_inactive == x_end + 1);
      }
    }
  }
}

TEST_CASE("Example 2: the geometric pull toward anger leaves the cube through P = -1") {
  const ModelSettings s;
  const Pad m0{0.164, 0.507, 0.152};
  const Pad anger = emotion_pad(EmotionLabel::kAnger, s.pad_table);
  const auto v = step_direction(anger, m0, s);
  REQUIRE(v);
  check_pad(*v, {-1.164000, 0.143341, 0.169246});
  CHECK((*v)[kP] / (anger[kP] - m0[kP]) == Approx(1.727003).margin(1e-6));  // t*
  CHECK_FALSE(in_octant(anger, m0));
  CHECK_FALSE(beyond(anger, m0));
  check_pad(emotion_phase_step(m0, anger, 0.867582, s), {0.153901, 0.508244, 0.153468});
}

TEST_CASE("Example 2: alma_literal picks the face behind the mood and lowers arousal (pitfall 1)") {
  ModelSettings s;
  s.pull_mode = PullMode::kAlmaLiteral;
  const Pad m0{0.164, 0.507, 0.152};
  const Pad anger = emotion_pad(EmotionLabel::kAnger, s.pad_table);
  const auto v = step_direction(anger, m0, s);
  REQUIRE(v);
  check_pad(*v, {-1.0, -0.404050, -0.030445});
  check_pad(emotion_phase_step(m0, anger, 0.867582, s), {0.155324, 0.503495, 0.151736});
}

TEST_CASE("alma_literal with a zero displacement component steps by the signs") {
  ModelSettings s;
  s.pull_mode = PullMode::kAlmaLiteral;
  const auto v = step_direction({0.5, 0.2, 0.0}, {0.1, 0.4, 0.0}, s);
  REQUIRE(v);
  check_pad(*v, {1.0, -1.0, 0.0}, 0);
}

TEST_CASE("A step direction shorter than `lowest` on every axis is undefined") {
  const ModelSettings s;
  CHECK_FALSE(step_direction({0.30005, 0.2, 0.1}, {0.3, 0.2, 0.10009}, s));
  CHECK(step_direction({0.3002, 0.2, 0.1}, {0.3, 0.2, 0.1}, s));
}

TEST_CASE("Property 8: pushes agree between pull modes when the centre has no zero component") {
  ModelSettings geometric, literal;
  literal.pull_mode = PullMode::kAlmaLiteral;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> axis(-1.0, 1.0);
  const Pad origin{0, 0, 0};
  for (int i = 0; i < 500; ++i) {
    const Pad ec{axis(rng), axis(rng), axis(rng)};
    const auto a = step_direction(ec, origin, geometric);
    const auto b = step_direction(ec, origin, literal);
    REQUIRE(a);
    REQUIRE(b);
    const double inf_norm = std::max({std::fabs(ec[0]), std::fabs(ec[1]), std::fabs(ec[2])});
    check_pad(*a, {ec[0] / inf_norm, ec[1] / inf_norm, ec[2] / inf_norm}, 1e-12);
    check_pad(*a, *b, 1e-12);
  }
}

TEST_CASE("Property 8: a geometric pull never moves against the sign of EC - M") {
  const ModelSettings s;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> axis(-1.0, 1.0), weight(0.0, 3.0);
  for (int i = 0; i < 2000; ++i) {
    const Pad m{axis(rng), axis(rng), axis(rng)};
    const Pad ec{axis(rng), axis(rng), axis(rng)};
    const auto v = step_direction(ec, m, s);
    if (!v) continue;
    const Pad moved = move_mood(m, weight(rng), *v, false, s.mood_steps);
    for (int k = 0; k < 3; ++k) {
      const double toward = ec[k] - m[k];
      const double step = moved[k] - m[k];
      CHECK(step * toward >= 0.0);
    }
  }
}

TEST_CASE("A push inside the emotion's octant never carries the mood across an axis plane") {
  const Pad moved = move_mood({0.001, 0.5, 0.5}, 1.0, {-1.0, 1.0, 1.0}, /*lock=*/true, 100);
  CHECK(moved[kP] == 0.0);
  const Pad unlocked = move_mood({0.001, 0.5, 0.5}, 1.0, {-1.0, 1.0, 1.0}, /*lock=*/false, 100);
  CHECK(unlocked[kP] < 0.0);
}

TEST_CASE("The emotion phase snaps onto a centre closer than snap_center, then pushes outward") {
  const ModelSettings s;
  const Pad ec{0.3, 0.4, 0.2};
  const Pad m{0.3005, 0.3996, 0.2009};
  const Pad next = emotion_phase_step(m, ec, 1.0, s);
  // Snapped to EC, in octant with equal norm: a push of W / S along EC / |EC|inf.
  check_pad(next, {0.3 + 0.75 / 100, 0.4 + 1.0 / 100, 0.2 + 0.5 / 100}, 1e-12);
}

TEST_CASE("The return step moves by c of the displacement and snaps below snap_default") {
  const ModelSettings s;
  CHECK(s.return_factor() == Approx(0.0075).margin(1e-15));
  const Pad m0{0.1, 0.2, 0.3};
  check_pad(return_step({-0.9, 0.2, 0.3}, m0, s), {-0.9 + 0.0075, 0.2, 0.3}, 1e-15);
  CHECK(return_step({0.1055, 0.1945, 0.3}, m0, s) == m0);
}

TEST_CASE("Property 8: mood labels flip exactly at norms 0.5 and 1.0, and zero counts as positive") {
  CHECK(intensity_word({0.5, 0.0, 0.0}) == "slightly");
  CHECK(intensity_word({std::nextafter(0.5, 1.0), 0.0, 0.0}) == "moderate");
  CHECK(intensity_word({1.0, 0.0, 0.0}) == "moderate");
  CHECK(intensity_word({std::nextafter(1.0, 2.0), 0.0, 0.0}) == "fully");
  CHECK(intensity_word({0.0, 0.0, 0.0}) == "neutral");
  CHECK(octant_name({0.0, 0.0, 0.0}) == "Neutral");
  CHECK(display_label({0.0, 0.0, 0.0}) == "Neutral");
  CHECK(octant_name({0.0, 0.0, -0.1}) == "Dependent");
  CHECK(octant_name({-0.1, 0.0, 0.0}) == "Hostile");
  CHECK(octant_name({0.0, -0.1, 0.0}) == "Relaxed");
  const std::pair<Pad, const char*> octants[] = {
      {{0.1, 0.1, 0.1}, "Exuberant"},    {{0.1, 0.1, -0.1}, "Dependent"}, {{0.1, -0.1, 0.1}, "Relaxed"},
      {{0.1, -0.1, -0.1}, "Docile"},     {{-0.1, 0.1, 0.1}, "Hostile"},   {{-0.1, 0.1, -0.1}, "Anxious"},
      {{-0.1, -0.1, 0.1}, "Disdainful"}, {{-0.1, -0.1, -0.1}, "Bored"},
  };
  for (const auto& [pad, name] : octants) CHECK(octant_name(pad) == name);
  CHECK(display_label({0.9, 0.9, 0.9}) == "fully Exuberant");
}

TEST_CASE("Labels parse and print both ways") {
  for (int i = 0; i <= kEmotionCount; ++i) {
    CHECK(parse_emotion_label(to_string(label_at(i))) == label_at(i));
  }
  CHECK_FALSE(parse_emotion_label("joy"));
  CHECK_FALSE(parse_emotion_label("Anger"));
}
