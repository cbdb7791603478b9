// read_affect_config: defaults, the shipped config.yaml, every kind of error naming its key.
#include "nadine/affect/affect_config.h"

#include <string>

#include "affect_test_util.h"

using namespace nadine::affect;
using nadine::ConfigError;
using nadine::ConfigNode;

namespace {

AffectConfig parse(const std::string& yaml) {
  return read_affect_config(ConfigNode::parse(yaml).child("affect"));
}

// The error text of reading `yaml`, or "" if it was accepted.
std::string error_of(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("An empty affect section gives the spec's defaults") {
  const AffectConfig config = parse("{}");
  const ModelSettings& s = config.model;
  CHECK(s.neuroticism_mode == NeuroticismMode::kStability);
  CHECK(s.modulation == ModulationMode::kAlmaCongruent);
  CHECK(s.pull_mode == PullMode::kGeometric);
  CHECK(s.pad_table == PadTable::kEkmanRm77);
  CHECK(s.decay_fn == DecayFn::kLinear);
  CHECK(s.kappa == 0.2);
  CHECK(s.max_baseline == 0.5);
  CHECK(s.emotion_decay_ms == 20000);
  CHECK(s.tick_ms == 500);
  CHECK(s.tanh_character == 0.2);
  CHECK(s.exp_end_ratio == 0.004);
  CHECK(s.mood_return_ms == 600000);
  CHECK(s.mood_steps == 100);
  CHECK(s.default_mood_impact == 0.25);
  CHECK(s.return_ref_ms == 1800000);
  CHECK(s.snap_default == 0.006);
  CHECK(s.snap_center == 0.001);
  CHECK(s.lowest == 1e-4);
  CHECK(s.eps_active == 1e-9);
  CHECK(s.theta_p == 0.25);
  CHECK(s.theta_m == 0.25);
  CHECK(s.theta_c == 0.3);
  CHECK(s.congruence_weights == std::array<double, 3>{1.0, 0.3, 0.3});
  CHECK_FALSE(config.contagion.enabled);
  CHECK(config.publish_period_ms == 500);
}

TEST_CASE("The shipped config.yaml reads cleanly and equals the defaults") {
  const ConfigNode root =
      ConfigNode::load_file(NADINE_SOURCE_DIR "/services/affect-engine/config.yaml", false);
  ConfigNode copy = root;
  const AffectConfig shipped = read_affect_config(copy.child("affect"));
  const AffectConfig defaults;
  CHECK(describe(shipped.model) == describe(defaults.model));
  CHECK(shipped.personality == defaults.personality);
  CHECK(shipped.contagion.enabled == defaults.contagion.enabled);
  CHECK(shipped.contagion.gain == defaults.contagion.gain);
  CHECK(shipped.contagion.min_confidence == defaults.contagion.min_confidence);
  CHECK(shipped.contagion.min_interval_ms == defaults.contagion.min_interval_ms);
  CHECK(shipped.publish_period_ms == defaults.publish_period_ms);
  CHECK(shipped.state_file == defaults.state_file);
}

TEST_CASE("Every model key is read") {
  const AffectConfig config = parse(R"(
affect:
  neuroticism_mode: alma_literal
  modulation: congruence
  pull_mode: alma_literal
  pad_table: alma_occ
  decay_fn: tanh
  kappa: 0.5
  max_baseline: 0.4
  emotion_decay_ms: 24480
  tick_ms: 510
  tanh_character: 0.3
  exp_end_ratio: 0.01
  mood_return_ms: 60000
  mood_steps: 10
  default_mood_impact: 0.2
  return_ref_ms: 900000
  snap_default: 0.01
  snap_center: 0.002
  lowest: 0.0002
  eps_active: 1.0e-8
  theta_p: 0.1
  theta_m: 0.2
  theta_c: 0.4
  congruence_weights: [1.0, 0.5, 0.2]
  contagion: {enabled: true, gain: 0.5, min_confidence: 0.6, min_interval_ms: 1000}
  publish_period_ms: 1000
)");
  const ModelSettings& s = config.model;
  CHECK(s.neuroticism_mode == NeuroticismMode::kAlmaLiteral);
  CHECK(s.modulation == ModulationMode::kCongruence);
  CHECK(s.pull_mode == PullMode::kAlmaLiteral);
  CHECK(s.pad_table == PadTable::kAlmaOcc);
  CHECK(s.decay_fn == DecayFn::kTanh);
  CHECK(s.kappa == 0.5);
  CHECK(s.max_baseline == 0.4);
  CHECK(s.emotion_decay_ms == 24480);
  CHECK(s.tick_ms == 510);
  CHECK(s.decay_calls() == 48);
  CHECK(s.tanh_character == 0.3);
  CHECK(s.exp_end_ratio == 0.01);
  CHECK(s.mood_return_ms == 60000);
  CHECK(s.mood_steps == 10);
  CHECK(s.default_mood_impact == 0.2);
  CHECK(s.return_ref_ms == 900000);
  CHECK(s.snap_default == 0.01);
  CHECK(s.snap_center == 0.002);
  CHECK(s.lowest == 0.0002);
  CHECK(s.eps_active == 1e-8);
  CHECK(s.theta_p == 0.1);
  CHECK(s.theta_m == 0.2);
  CHECK(s.theta_c == 0.4);
  CHECK(s.congruence_weights == std::array<double, 3>{1.0, 0.5, 0.2});
  CHECK(config.contagion.enabled);
  CHECK(config.contagion.gain == 0.5);
  CHECK(config.contagion.min_confidence == 0.6);
  CHECK(config.contagion.min_interval_ms == 1000);
  CHECK(config.publish_period_ms == 1000);
}

TEST_CASE("The alma_compat profile sets the three ALMA choices, and explicit keys still win") {
  const ModelSettings compat = parse("affect: {profile: alma_compat}").model;
  CHECK(compat.neuroticism_mode == NeuroticismMode::kAlmaLiteral);
  CHECK(compat.pull_mode == PullMode::kAlmaLiteral);
  CHECK(compat.pad_table == PadTable::kAlmaOcc);
  const ModelSettings mixed = parse("affect: {profile: alma_compat, pad_table: ekman_rm77}").model;
  CHECK(mixed.pad_table == PadTable::kEkmanRm77);
  CHECK(mixed.pull_mode == PullMode::kAlmaLiteral);
}

TEST_CASE("Personality on each scale converts to [-1, 1]") {
  const AffectConfig ocean = parse("affect: {personality: {O: 0.3, C: 0.5, E: 0.2, A: 0.4, N: 0.6}}");
  CHECK(ocean.personality == Personality{0.3, 0.5, 0.2, 0.4, 0.6});
  const AffectConfig likert =
      parse("affect: {personality_scale: likert5, personality: {O: 5, C: 1, E: 3, A: 4, N: 2}}");
  CHECK(likert.personality == Personality{1.0, -1.0, 0.0, 0.5, -0.5});
  const AffectConfig unit =
      parse("affect: {personality_scale: unit, personality: {O: 1, C: 0, E: 0.5, A: 0.25, N: 0.75}}");
  CHECK(unit.personality == Personality{1.0, -1.0, 0.0, -0.5, 0.5});
}

TEST_CASE("Config errors name the key") {
  const std::pair<const char*, const char*> cases[] = {
      {"affect: {tick_ms: 0}", "affect.tick_ms"},
      {"affect: {emotion_decay_ms: 20001}", "affect.emotion_decay_ms"},
      {"affect: {tick_ms: 300}", "affect.emotion_decay_ms"},  // 20000 is no multiple of 300
      {"affect: {decay_fn: cubic}", "affect.decay_fn"},
      {"affect: {modulation: strong}", "affect.modulation"},
      {"affect: {neuroticism_mode: neurotic}", "affect.neuroticism_mode"},
      {"affect: {pull_mode: magnetic}", "affect.pull_mode"},
      {"affect: {pad_table: plutchik}", "affect.pad_table"},
      {"affect: {profile: fancy}", "affect.profile"},
      {"affect: {kappa: -0.1}", "affect.kappa"},
      {"affect: {kappa: strong}", "affect.kappa"},
      {"affect: {max_baseline: 1.5}", "affect.max_baseline"},
      {"affect: {mood_return_ms: 4500}", "affect.mood_return_ms"},
      {"affect: {mood_return_ms: 5000, mood_steps: 1}", "affect.mood_return_ms"},  // c = 90 >= 1
      {"affect: {mood_steps: 0}", "affect.mood_steps"},
      {"affect: {mood_steps: 2.5}", "affect.mood_steps"},
      {"affect: {tanh_character: 0}", "affect.tanh_character"},
      {"affect: {exp_end_ratio: 1}", "affect.exp_end_ratio"},
      {"affect: {default_mood_impact: 0}", "affect.default_mood_impact"},
      {"affect: {eps_active: 0.5}", "affect.eps_active"},
      {"affect: {congruence_weights: [1, 2]}", "affect.congruence_weights"},
      {"affect: {congruence_weights: [1, -2, 0]}", "affect.congruence_weights"},
      {"affect: {personality: {N: 1.5}}", "affect.personality.N"},
      {"affect: {personality: {Q: 0.1}}", "affect.personality.Q"},
      {"affect: {personality_scale: likert5, personality: {O: 0.5}}", "affect.personality.O"},
      {"affect: {personality_scale: percent}", "affect.personality_scale"},
      {"affect: {contagion: {gain: 2}}", "affect.contagion.gain"},
      {"affect: {contagion: {enabled: maybe}}", "affect.contagion.enabled"},
      {"affect: {contagion: {loud: true}}", "affect.contagion.loud"},
      {"affect: {publish_period_ms: 0}", "affect.publish_period_ms"},
      {"affect: {tick_ms: 500, bogus: 1}", "affect.bogus"},
  };
  for (const auto& [yaml, key] : cases) {
    INFO(yaml);
    const std::string error = error_of(yaml);
    CHECK(error.find(key) != std::string::npos);
    CHECK(error.find("<inline>:") == 0);
  }
  CHECK(error_of("affect: {bogus: 1}").find("unknown key") != std::string::npos);
  CHECK(error_of("affect: {tick_ms: 300}").find("multiple of tick_ms") != std::string::npos);
}

TEST_CASE("The settings hash tells model settings apart") {
  ModelSettings a, b;
  CHECK(settings_hash(a) == settings_hash(b));
  CHECK(settings_hash(a).size() == 16);
  b.kappa = 0.21;
  CHECK(settings_hash(a) != settings_hash(b));
}
