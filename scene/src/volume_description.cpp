// Volume descriptions from node extras and from the JSON sidecar; see volume_description.h for
// the fields and docs/authoring-volumes.md for the artist's view of them.
#include "probekit/scene/volume_description.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/world/probe_world.h"
#include "volume_fields.h"

namespace probekit::scene {
namespace detail {
namespace {

constexpr std::string_view kPrefix = "probekit_";
constexpr std::array<std::string_view, 7> kCommonFields = {
    "density", "spacing", "fade", "priority", "environment_map", "environment_capture_point", "overrides"};
constexpr std::array<std::string_view, 5> kSidecarFields = {"name", "centre", "half_extents", "size", "rotation"};
// Keys with our prefix that belong to other features (lights), skipped by the volume parser.
constexpr std::array<std::string_view, 1> kOtherPrefixedKeys = {"probekit_light"};

template <std::size_t N>
bool contains(const std::array<std::string_view, N>& names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

template <std::size_t N>
std::string join(const std::array<std::string_view, N>& names, std::string_view prefix) {
  std::string out;
  for (std::string_view n : names) {
    if (!out.empty()) out += ", ";
    out += std::string(prefix) + std::string(n);
  }
  return out;
}

Result<LightingOverrides> read_overrides(const Json& value, const JsonPath& where);

// Reads one of the fields both forms share into `fields`.
Status read_common_field(VolumeFields& fields, std::string_view name, const Json& value, const JsonPath& where) {
  if (name == "density") {
    std::array<std::uint64_t, 3> n{};
    if (value.is_array()) {
      if (value.size() != 3) return where.error("expected an integer or an array of 3 integers");
      for (std::size_t a = 0; a < 3; ++a) {
        auto v = read_uint(value[a], where.index(a));
        if (!v) return v.error();
        n[a] = *v;
      }
    } else {
      auto v = read_uint(value, where);
      if (!v) return v.error();
      n = {*v, *v, *v};
    }
    for (std::size_t a = 0; a < 3; ++a) {
      if (n[a] < 1 || n[a] > kMaxDensityPerAxis) {
        return where.error("probes per axis must be between 1 and " + std::to_string(kMaxDensityPerAxis) + ", found " +
                           std::to_string(n[a]));
      }
    }
    fields.density = ProbeGridDims{static_cast<std::uint32_t>(n[0]), static_cast<std::uint32_t>(n[1]),
                                   static_cast<std::uint32_t>(n[2])};
  } else if (name == "spacing") {
    auto v = read_scalar_or_vec3(value, where);
    if (!v) return v.error();
    for (int a = 0; a < 3; ++a) {
      if (!((*v)[a] > 0.0f)) return where.error("spacing must be greater than 0 metres");
    }
    fields.spacing = *v;
  } else if (name == "fade") {
    auto v = read_scalar_or_vec3(value, where);
    if (!v) return v.error();
    for (int a = 0; a < 3; ++a) {
      if (!((*v)[a] > 0.0f)) return where.error("fade must be greater than 0 metres (a zero fade is a hard edge)");
    }
    fields.fade = *v;
  } else if (name == "priority") {
    auto v = read_int(value, where);
    if (!v) return v.error();
    if (*v < -1000000 || *v > 1000000) return where.error("priority must be between -1000000 and 1000000");
    fields.priority = static_cast<std::int32_t>(*v);
  } else if (name == "environment_map") {
    auto v = read_bool(value, where, true);
    if (!v) return v.error();
    fields.environment_map = *v;
  } else if (name == "environment_capture_point") {
    auto v = read_vec3(value, where);
    if (!v) return v.error();
    if (!within_world_limit(*v)) {
      return where.error("the capture point lies more than " + std::to_string(static_cast<int>(kMaxWorldCoordinate)) +
                         " m from the origin");
    }
    fields.environment_capture_point = *v;
  } else if (name == "overrides") {
    auto v = read_overrides(value, where);
    if (!v) return v.error();
    fields.overrides = std::move(*v);
  }
  return Ok{};
}

// Reads every field of an object whose keys are `prefix` + field name. Keys without the prefix
// are skipped when a prefix is given (node extras hold other people's properties too).
// In the sidecar (`sidecar` true) the box fields are read by the caller and skipped here.
Status read_fields(VolumeFields& fields, const Json& object, std::string_view prefix, const JsonPath& where,
                   bool skip_marker, bool sidecar) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    const std::string& key = it.key();
    if (!prefix.empty()) {
      if (key.compare(0, prefix.size(), prefix) != 0) continue;
      if (contains(kOtherPrefixedKeys, key)) continue;
      if (skip_marker && key == "probekit_volume") continue;
    }
    if (sidecar && contains(kSidecarFields, key)) continue;
    const std::string_view name = std::string_view(key).substr(prefix.size());
    if (!contains(kCommonFields, name)) {
      return where.member(key).error("unknown volume field; the fields are " +
                                     (sidecar ? join(kSidecarFields, "") + ", " : std::string()) +
                                     join(kCommonFields, prefix));
    }
    auto status = read_common_field(fields, name, it.value(), where.member(key));
    if (!status) return status;
  }
  if (fields.density && fields.spacing) {
    return where.error("give either " + std::string(prefix) + "density or " + std::string(prefix) +
                       "spacing, not both");
  }
  return Ok{};
}

Result<Vec3> read_unit_direction(const Json& value, const JsonPath& where) {
  auto v = read_vec3(value, where);
  if (!v) return v.error();
  if (!(length(*v) > 0.0f)) return where.error("direction must not be the zero vector");
  return normalize(*v);
}

// Rejects keys other than `allowed` in an override object.
template <std::size_t N>
Status check_keys(const Json& object, const std::array<std::string_view, N>& allowed, const JsonPath& where) {
  if (!object.is_object()) return where.error("expected an object, found " + describe_kind(object));
  for (auto it = object.begin(); it != object.end(); ++it) {
    if (!contains(allowed, it.key())) {
      return where.member(it.key()).error("unknown field; the fields are " + join(allowed, ""));
    }
  }
  return Ok{};
}

template <std::size_t N>
Status require_keys(const Json& object, const std::array<std::string_view, N>& required, const JsonPath& where) {
  for (std::string_view key : required) {
    if (find_member(object, key) == nullptr) return where.error("missing required field '" + std::string(key) + "'");
  }
  return Ok{};
}

// {"direction": [x, y, z], "illuminance": [r, g, b]}
Status read_directional_override(const Json& item, const JsonPath& p, LightingOverrides& out) {
  constexpr std::array<std::string_view, 2> kKeys = {"direction", "illuminance"};
  if (auto s = check_keys(item, kKeys, p); !s) return s.error();
  if (auto s = require_keys(item, kKeys, p); !s) return s.error();
  auto d = read_unit_direction(item["direction"], p.member("direction"));
  if (!d) return d.error();
  auto e = read_vec3(item["illuminance"], p.member("illuminance"));
  if (!e) return e.error();
  out.directional.push_back({*d, *e});
  return Ok{};
}

// {"radiance": [r, g, b]}
Status read_ambient_override(const Json& item, const JsonPath& p, LightingOverrides& out) {
  constexpr std::array<std::string_view, 1> kKeys = {"radiance"};
  if (auto s = check_keys(item, kKeys, p); !s) return s.error();
  if (auto s = require_keys(item, kKeys, p); !s) return s.error();
  auto r = read_vec3(item["radiance"], p.member("radiance"));
  if (!r) return r.error();
  out.ambient.push_back({*r});
  return Ok{};
}

// {"centre": [x, y, z], "radius": metres, "radiance": [r, g, b]}
Status read_sphere_override(const Json& item, const JsonPath& p, LightingOverrides& out) {
  constexpr std::array<std::string_view, 3> kKeys = {"centre", "radius", "radiance"};
  if (auto s = check_keys(item, kKeys, p); !s) return s.error();
  if (auto s = require_keys(item, kKeys, p); !s) return s.error();
  auto c = read_vec3(item["centre"], p.member("centre"));
  if (!c) return c.error();
  auto radius = read_float(item["radius"], p.member("radius"));
  if (!radius) return radius.error();
  if (!(*radius > 0.0f)) return p.member("radius").error("radius must be greater than 0 metres");
  auto r = read_vec3(item["radiance"], p.member("radiance"));
  if (!r) return r.error();
  out.spheres.push_back({*c, *radius, *r});
  return Ok{};
}

// {"centre", "half_u", "half_v", "radiance"[, "two_sided"]}
Status read_rectangle_override(const Json& item, const JsonPath& p, LightingOverrides& out) {
  constexpr std::array<std::string_view, 5> kKeys = {"centre", "half_u", "half_v", "radiance", "two_sided"};
  constexpr std::array<std::string_view, 4> kRequired = {"centre", "half_u", "half_v", "radiance"};
  if (auto s = check_keys(item, kKeys, p); !s) return s.error();
  if (auto s = require_keys(item, kRequired, p); !s) return s.error();
  RectLightOverride rect;
  auto c = read_vec3(item["centre"], p.member("centre"));
  if (!c) return c.error();
  auto u = read_vec3(item["half_u"], p.member("half_u"));
  if (!u) return u.error();
  auto v = read_vec3(item["half_v"], p.member("half_v"));
  if (!v) return v.error();
  auto r = read_vec3(item["radiance"], p.member("radiance"));
  if (!r) return r.error();
  if (!(length(*u) > 0.0f) || !(length(*v) > 0.0f)) return p.error("half_u and half_v must be non-zero");
  if (std::fabs(dot(*u, *v)) > 1e-3f * length(*u) * length(*v)) {
    return p.error("half_u and half_v must be perpendicular");
  }
  rect.centre = *c;
  rect.half_u = *u;
  rect.half_v = *v;
  rect.radiance = *r;
  if (const Json* t = find_member(item, "two_sided")) {
    auto b = read_bool(*t, p.member("two_sided"), true);
    if (!b) return b.error();
    rect.two_sided = *b;
  }
  out.rectangles.push_back(rect);
  return Ok{};
}

Result<LightingOverrides> read_overrides(const Json& value, const JsonPath& where) {
  // Blender's UI edits strings more easily than nested dictionaries, so a string holding the
  // JSON object is accepted as well.
  if (value.is_string()) {
    const std::string& text = value.get_ref<const std::string&>();
    auto parsed = parse_json({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}, where);
    if (!parsed) return parsed.error();
    if (parsed->is_string()) return where.error("expected an object of overrides, found a string");
    return read_overrides(*parsed, where);
  }
  constexpr std::array<std::string_view, 4> kKinds = {"directional", "ambient", "spheres", "rectangles"};
  constexpr std::array<Status (*)(const Json&, const JsonPath&, LightingOverrides&), 4> kReaders = {
      read_directional_override, read_ambient_override, read_sphere_override, read_rectangle_override};
  if (auto s = check_keys(value, kKinds, where); !s) return s.error();
  LightingOverrides out;
  std::size_t total = 0;
  for (std::size_t k = 0; k < kKinds.size(); ++k) {
    const Json* list = find_member(value, kKinds[k]);
    if (list == nullptr) continue;
    const JsonPath list_path = where.member(kKinds[k]);
    if (!list->is_array()) return list_path.error("expected an array, found " + describe_kind(*list));
    total += list->size();
    if (total > kMaxOverridesPerVolume) {
      return where.error("more than " + std::to_string(kMaxOverridesPerVolume) + " overrides in one volume");
    }
    for (std::size_t i = 0; i < list->size(); ++i) {
      if (auto s = kReaders[k]((*list)[i], list_path.index(i), out); !s) return s.error();
    }
  }
  return out;
}

std::string axis_name(int a) { return a == 0 ? "x" : (a == 1 ? "y" : "z"); }

std::string metres(float v) {
  std::string s = std::to_string(v);
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s + " m";
}

}  // namespace

Result<std::optional<VolumeFields>> read_volume_extras(const Json& extras, const JsonPath& where) {
  if (!extras.is_object()) return std::optional<VolumeFields>{};
  const Json* marker = find_member(extras, "probekit_volume");
  if (marker == nullptr) {
    // Volume fields without the marker are almost always a forgotten marker: say so.
    for (auto it = extras.begin(); it != extras.end(); ++it) {
      const std::string& key = it.key();
      if (key.compare(0, kPrefix.size(), kPrefix) == 0 && !contains(kOtherPrefixedKeys, key)) {
        return where.member(key).error("this node has volume fields but no probekit_volume = true");
      }
    }
    return std::optional<VolumeFields>{};
  }
  const JsonPath marker_path = where.member("probekit_volume");
  VolumeFields fields;
  if (marker->is_object()) {
    for (auto it = extras.begin(); it != extras.end(); ++it) {
      const std::string& key = it.key();
      if (key != "probekit_volume" && key.compare(0, kPrefix.size(), kPrefix) == 0 &&
          !contains(kOtherPrefixedKeys, key)) {
        return where.member(key).error(
            "give the volume fields either inside the probekit_volume object or as "
            "probekit_* keys, not both");
      }
    }
    auto status = read_fields(fields, *marker, "", marker_path, false, false);
    if (!status) return status.error();
    return std::optional<VolumeFields>{std::move(fields)};
  }
  auto on = read_bool(*marker, marker_path, true);
  if (!on)
    return Error{on.error().file, on.error().element, on.error().message + " or an object of volume fields",
                 on.error().kind};
  if (!*on) return std::optional<VolumeFields>{};
  auto status = read_fields(fields, extras, kPrefix, where, true, false);
  if (!status) return status.error();
  return std::optional<VolumeFields>{std::move(fields)};
}

Result<OrientedBox> box_from_transform(const Affine& world, const JsonPath& where, bool* sheared) {
  if (!world.finite()) return where.error("the node's world transform is not finite");
  Vec3 axis[3];
  float half[3];
  for (int a = 0; a < 3; ++a) {
    axis[a] = Vec3{static_cast<float>(world.linear(0, a)), static_cast<float>(world.linear(1, a)),
                   static_cast<float>(world.linear(2, a))};
    half[a] = length(axis[a]);
    if (!(half[a] >= kMinHalfExtent)) {
      return where.error("the node's scale collapses the volume along its " + axis_name(a) + " axis (half extent " +
                         metres(half[a]) + ")");
    }
    axis[a] = axis[a] * (1.0f / half[a]);
  }
  *sheared = std::fabs(dot(axis[0], axis[1])) > 1e-3f || std::fabs(dot(axis[0], axis[2])) > 1e-3f ||
             std::fabs(dot(axis[1], axis[2])) > 1e-3f;
  // Gram-Schmidt, then the third axis from the first two: always a proper rotation, so a
  // mirrored node gives the same box as its unmirrored twin.
  const Vec3 e0 = axis[0];
  const Vec3 e1 = normalize(axis[1] - e0 * dot(axis[1], e0));
  const Vec3 e2 = cross(e0, e1);
  if (!(length(e1) > 0.5f)) return where.error("the node's transform maps two volume axes onto one line");
  OrientedBox box;
  box.centre = world.translation();
  box.rotation = quat_from_rotation(Mat3::from_columns(e0, e1, e2));
  box.half_extents = {half[0], half[1], half[2]};
  return box;
}

Result<VolumeDescription> finish_volume(const VolumeFields& fields, const OrientedBox& box, std::string name,
                                        std::string source, const JsonPath& where) {
  for (int a = 0; a < 3; ++a) {
    if (!(std::fabs(box.centre[a]) <= kMaxWorldCoordinate)) {
      return where.error("volume centre lies more than " + std::to_string(static_cast<int>(kMaxWorldCoordinate)) +
                         " m from the origin");
    }
    if (!(box.half_extents[a] >= kMinHalfExtent && box.half_extents[a] <= kMaxWorldCoordinate)) {
      return where.error("volume half extent " + metres(box.half_extents[a]) + " along " + axis_name(a) +
                         " is out of range");
    }
  }
  VolumeDescription out;
  out.name = std::move(name);
  out.source = std::move(source);
  out.box = box;
  if (fields.density) {
    out.density = *fields.density;
  } else {
    const Vec3 spacing =
        fields.spacing.value_or(Vec3{kDefaultProbeSpacing, kDefaultProbeSpacing, kDefaultProbeSpacing});
    std::uint32_t n[3];
    for (int a = 0; a < 3; ++a) {
      n[a] = density_for_spacing(box.half_extents[a], spacing[a]);
      if (n[a] == 0) {
        return where.error("spacing " + metres(spacing[a]) + " along " + axis_name(a) + " gives more than " +
                               std::to_string(kMaxDensityPerAxis) + " probes per axis",
                           ErrorKind::limit);
      }
    }
    out.density = {n[0], n[1], n[2]};
    out.spacing = fields.spacing;
  }
  if (out.density.count() > kMaxProbesPerVolume) {
    return where.error("volume has " + std::to_string(out.density.count()) + " probes, more than the limit of " +
                           std::to_string(kMaxProbesPerVolume) + "; use a coarser density or spacing",
                       ErrorKind::limit);
  }
  for (int a = 0; a < 3; ++a) {
    const float h = box.half_extents[a];
    if (fields.fade) {
      const float f = (*fields.fade)[a];
      if (f > h) {
        return where.error("fade " + metres(f) + " along " + axis_name(a) + " exceeds the half extent " + metres(h));
      }
      out.fade_distance[a] = f;
    } else {
      out.fade_distance[a] = std::min(kDefaultFadeDistance, h);
    }
  }
  out.priority = fields.priority;
  out.environment_map = fields.environment_map;
  out.environment_capture_point = fields.environment_capture_point.value_or(box.centre);
  out.overrides = fields.overrides;
  return out;
}

}  // namespace detail

bool within_world_limit(const Vec3& p) {
  // Written so that NaN fails.
  return std::fabs(p.x) <= kMaxWorldCoordinate && std::fabs(p.y) <= kMaxWorldCoordinate &&
         std::fabs(p.z) <= kMaxWorldCoordinate;
}

std::uint32_t density_for_spacing(float half_extent, float spacing) {
  if (!(spacing > 0.0f) || !(half_extent >= 0.0f)) return 0;
  const double n = std::round(2.0 * static_cast<double>(half_extent) / static_cast<double>(spacing)) + 1.0;
  if (!(n <= static_cast<double>(kMaxDensityPerAxis))) return 0;
  return static_cast<std::uint32_t>(n);
}

ProbeVolume to_probe_volume(const VolumeDescription& description, std::int32_t environment_map) {
  ProbeVolume volume = make_probe_volume(description.box, description.density, description.fade_distance);
  volume.name = description.name;
  volume.priority = description.priority;
  volume.environment_map = environment_map;
  volume.overrides = description.overrides;
  return volume;
}

Result<std::vector<VolumeDescription>> read_volumes_json_from_memory(std::span<const std::uint8_t> bytes,
                                                                     const std::string& name) {
  using detail::Json;
  using detail::JsonPath;
  const JsonPath root{&name, {}};
  auto parsed = detail::parse_json(bytes, root);
  if (!parsed) return parsed.error();
  const Json& doc = *parsed;
  if (!doc.is_object())
    return root.error("expected a JSON object with a \"volumes\" array, found " + detail::describe_kind(doc));
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    if (it.key() == "volumes") continue;
    if (it.key() == "version") {
      auto v = detail::read_uint(it.value(), root.member("version"));
      if (!v) return v.error();
      if (*v != 1) {
        return root.member("version").error(
            "unsupported: sidecar version " + std::to_string(*v) + " (this build reads version 1)",
            ErrorKind::unsupported);
      }
      continue;
    }
    return root.member(it.key()).error("unknown top-level field; the fields are version, volumes");
  }
  const Json* list = detail::find_member(doc, "volumes");
  if (list == nullptr) return root.error("missing the \"volumes\" array");
  if (!list->is_array())
    return root.member("volumes").error("expected an array, found " + detail::describe_kind(*list));
  if (list->size() > kMaxVolumes)
    return root.member("volumes").error("more than " + std::to_string(kMaxVolumes) + " volumes");

  std::vector<VolumeDescription> out;
  out.reserve(list->size());
  for (std::size_t i = 0; i < list->size(); ++i) {
    const Json& item = (*list)[i];
    const JsonPath where = root.member("volumes").index(i);
    if (!item.is_object()) return where.error("expected an object, found " + detail::describe_kind(item));
    detail::VolumeFields fields;
    if (auto s = detail::read_fields(fields, item, "", where, false, true); !s) return s.error();
    std::string volume_name;
    if (const Json* n = detail::find_member(item, "name")) {
      auto s = detail::read_string(*n, where.member("name"));
      if (!s) return s.error();
      if (s->size() > kMaxPathBytes)
        return where.member("name").error("name is longer than " + std::to_string(kMaxPathBytes) + " bytes");
      volume_name = std::move(*s);
    }
    OrientedBox box;
    const Json* centre = detail::find_member(item, "centre");
    if (centre == nullptr) return where.error("missing required field 'centre'");
    auto c = detail::read_vec3(*centre, where.member("centre"));
    if (!c) return c.error();
    box.centre = *c;
    const Json* half = detail::find_member(item, "half_extents");
    const Json* size = detail::find_member(item, "size");
    if ((half == nullptr) == (size == nullptr)) return where.error("give exactly one of 'half_extents' and 'size'");
    auto h =
        detail::read_vec3(half != nullptr ? *half : *size, where.member(half != nullptr ? "half_extents" : "size"));
    if (!h) return h.error();
    box.half_extents = half != nullptr ? *h : *h * 0.5f;
    if (const Json* r = detail::find_member(item, "rotation")) {
      auto q = detail::read_float_array(*r, 4, where.member("rotation"));
      if (!q) return q.error();
      const Quat raw{(*q)[0], (*q)[1], (*q)[2], (*q)[3]};
      const float len = std::sqrt(raw.x * raw.x + raw.y * raw.y + raw.z * raw.z + raw.w * raw.w);
      if (!(std::fabs(len - 1.0f) <= 1e-3f)) {
        return where.member("rotation")
            .error("rotation must be a unit quaternion [x, y, z, w] (its length is " + std::to_string(len) + ")");
      }
      box.rotation = normalize(raw);
    }
    auto volume = detail::finish_volume(fields, box, std::move(volume_name),
                                        name + ": volumes[" + std::to_string(i) + "]", where);
    if (!volume) return volume.error();
    out.push_back(std::move(*volume));
  }
  return out;
}

Result<std::vector<VolumeDescription>> read_volumes_json(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Error{name, {}, "is a folder, not a volumes file", ErrorKind::io};
  auto bytes = read_file(path, std::size_t{64} << 20);
  if (!bytes) return Error{name, {}, bytes.error().message, bytes.error().kind};
  return read_volumes_json_from_memory(*bytes, name);
}

}  // namespace probekit::scene
