#include "nadine/spy/foxglove_views.h"

#include "nadine/dds/topics.h"
#include "nadine/spy/type_registry.h"

namespace nadine::spy {

namespace {

using nlohmann::json;

const std::string kVideo(dds::topics::kVideoFrame.name);
const std::string kFaces(dds::topics::kFaces.name);
const std::string kCompressed = kVideo + "/compressed";
const std::string kRaw = kVideo + "/raw";
const std::string kAnnotations = kFaces + "/annotations";

// JSON Schemas of Foxglove's well-known message types (the fields the spy fills).
json time_schema() {
  return {
      {"type", "object"},
      {"properties",
       {{"sec", {{"type", "integer"}, {"minimum", 0}}}, {"nsec", {{"type", "integer"}, {"minimum", 0}}}}}};
}
json bytes_schema() {
  return {{"type", "string"}, {"contentEncoding", "base64"}};
}
json color_schema() {
  return {{"type", "object"},
          {"properties",
           {{"r", {{"type", "number"}}},
            {"g", {{"type", "number"}}},
            {"b", {{"type", "number"}}},
            {"a", {{"type", "number"}}}}}};
}
json point2_schema() {
  return {{"type", "object"}, {"properties", {{"x", {{"type", "number"}}}, {"y", {{"type", "number"}}}}}};
}

std::string compressed_image_schema() {
  return json{{"title", "foxglove.CompressedImage"},
              {"type", "object"},
              {"properties",
               {{"timestamp", time_schema()},
                {"frame_id", {{"type", "string"}}},
                {"data", bytes_schema()},
                {"format", {{"type", "string"}}}}}}
      .dump();
}

std::string raw_image_schema() {
  return json{{"title", "foxglove.RawImage"},
              {"type", "object"},
              {"properties",
               {{"timestamp", time_schema()},
                {"frame_id", {{"type", "string"}}},
                {"width", {{"type", "integer"}}},
                {"height", {{"type", "integer"}}},
                {"encoding", {{"type", "string"}}},
                {"step", {{"type", "integer"}}},
                {"data", bytes_schema()}}}}
      .dump();
}

std::string image_annotations_schema() {
  const json points_annotation = {{"type", "object"},
                                  {"properties",
                                   {{"timestamp", time_schema()},
                                    {"type", {{"type", "integer"}}},
                                    {"points", {{"type", "array"}, {"items", point2_schema()}}},
                                    {"outline_color", color_schema()},
                                    {"outline_colors", {{"type", "array"}, {"items", color_schema()}}},
                                    {"fill_color", color_schema()},
                                    {"thickness", {{"type", "number"}}}}}};
  const json text_annotation = {{"type", "object"},
                                {"properties",
                                 {{"timestamp", time_schema()},
                                  {"position", point2_schema()},
                                  {"text", {{"type", "string"}}},
                                  {"font_size", {{"type", "number"}}},
                                  {"text_color", color_schema()},
                                  {"background_color", color_schema()}}}};
  return json{{"title", "foxglove.ImageAnnotations"},
              {"type", "object"},
              {"properties",
               {{"circles", {{"type", "array"}, {"items", {{"type", "object"}}}}},
                {"points", {{"type", "array"}, {"items", points_annotation}}},
                {"texts", {{"type", "array"}, {"items", text_annotation}}}}}}
      .dump();
}

json foxglove_time(std::int64_t unix_ns) {
  if (unix_ns < 0) unix_ns = 0;
  return {{"sec", unix_ns / 1'000'000'000}, {"nsec", unix_ns % 1'000'000'000}};
}

json color(double r, double g, double b, double a) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}

}  // namespace

bool has_views(const std::string& topic) {
  return topic == kVideo || topic == kFaces;
}

std::vector<ChannelSpec> channels_for(const std::vector<std::string>& topics) {
  std::vector<ChannelSpec> out;
  for (const auto& t : topics) {
    const dds::TopicSpec* spec = dds::find_topic(t);
    if (spec == nullptr) continue;
    out.push_back({t, "cdr", std::string(spec->type_name), "omgidl", idl_text(), t});
  }
  for (const auto& t : topics) {
    if (t == kVideo) {
      out.push_back(
          {kCompressed, "json", "foxglove.CompressedImage", "jsonschema", compressed_image_schema(), t});
      out.push_back({kRaw, "json", "foxglove.RawImage", "jsonschema", raw_image_schema(), t});
    } else if (t == kFaces) {
      out.push_back(
          {kAnnotations, "json", "foxglove.ImageAnnotations", "jsonschema", image_annotations_schema(), t});
    }
  }
  return out;
}

std::vector<ViewMessage> derive_views(const ReceivedSample& s) {
  if (!s.sample.is_object()) return {};
  // The sample's own stamp: a FaceArray carries the stamp of the frame it was found in, so the
  // image and its annotations get the same timestamp (Foxglove's Image panel pairs them by it).
  // Without one, the writer's source stamp, else the receive time.
  const json own = s.sample.value("stamp", json(0));
  const std::int64_t stamp = own.is_number_integer() && own.get<std::int64_t>() > 0 ? own.get<std::int64_t>()
                             : s.source_ns > 0                                      ? s.source_ns
                                                                                    : s.received_unix_ns;
  if (s.topic == kVideo) {
    const std::string encoding = s.sample.value("encoding", "");
    const std::string frame_id = "camera_" + std::to_string(s.sample.value("camera_id", 0));
    if (encoding == "jpeg" || encoding == "png") {
      json m = {{"timestamp", foxglove_time(stamp)},
                {"frame_id", frame_id},
                {"format", encoding},
                {"data", s.sample.value("data", "")}};
      return {{kCompressed, m.dump()}};
    }
    if (encoding == "bgr8" || encoding == "gray8" || encoding == "rgb8" || encoding == "mono8") {
      const unsigned width = s.sample.value("width", 0u);
      const unsigned channels = (encoding == "gray8" || encoding == "mono8") ? 1 : 3;
      json m = {{"timestamp", foxglove_time(stamp)},
                {"frame_id", frame_id},
                {"width", width},
                {"height", s.sample.value("height", 0u)},
                {"encoding", encoding == "gray8" ? "mono8" : encoding},
                {"step", width * channels},
                {"data", s.sample.value("data", "")}};
      return {{kRaw, m.dump()}};
    }
    return {};
  }
  if (s.topic == kFaces) {
    json points = json::array(), texts = json::array();
    for (const auto& face : s.sample.value("faces", json::array())) {
      const json box = face.value("bbox", json::object());
      const double x = box.value("x", 0.0), y = box.value("y", 0.0), w = box.value("width", 0.0),
                   h = box.value("height", 0.0);
      const bool known = !face.value("user_id", "").empty();
      points.push_back({{"timestamp", foxglove_time(stamp)},
                        {"type", 2},  // LINE_LOOP
                        {"points", json::array({{{"x", x}, {"y", y}},
                                                {{"x", x + w}, {"y", y}},
                                                {{"x", x + w}, {"y", y + h}},
                                                {{"x", x}, {"y", y + h}}})},
                        {"outline_color", known ? color(0.2, 0.9, 0.3, 1) : color(1, 0.7, 0.1, 1)},
                        {"outline_colors", json::array()},
                        {"fill_color", color(0, 0, 0, 0)},
                        {"thickness", 2}});
      std::string label = face.value("name", "");
      if (label.empty()) label = known ? face.value("user_id", "") : "unknown";
      const json expression = face.value("expression", json::object());
      if (!expression.value("label", "").empty()) label += " · " + expression.value("label", "");
      texts.push_back({{"timestamp", foxglove_time(stamp)},
                       {"position", {{"x", x}, {"y", y > 14 ? y - 14 : y + h + 2}}},
                       {"text", label},
                       {"font_size", 14},
                       {"text_color", color(1, 1, 1, 1)},
                       {"background_color", color(0, 0, 0, 0.6)}});
    }
    json m = {{"circles", json::array()}, {"points", points}, {"texts", texts}};
    return {{kAnnotations, m.dump()}};
  }
  return {};
}

}  // namespace nadine::spy
