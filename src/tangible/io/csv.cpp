#include "tangible/io/csv.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "tangible/core/file_io.h"

namespace tangible {

namespace {
constexpr double kMaxTrajectoryCoordinate = 1e30;
}  // namespace
namespace {

constexpr std::string_view kWorldHeader = "t_ms,x,y,z";
constexpr std::string_view kDeviceHeader = "t_ms,dx_mm,dy_mm,dz_mm";
constexpr std::string_view kTraceHeader =
    "tick,t_ms,hip_x,hip_y,hip_z,proxy_x,proxy_y,proxy_z,fx,fy,fz,contact,primitive_kind,primitive_id,iterations,"
    "query_ns";
constexpr std::size_t kTraceFields = 16;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Walks lines, numbering them from 1; skips lines that are empty after trimming.
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {}
  bool next(std::string_view& line, std::size_t& number) {
    while (pos_ < text_.size()) {
      const std::size_t end = text_.find('\n', pos_);
      const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
      std::string_view raw = text_.substr(pos_, stop - pos_);
      pos_ = stop + 1;
      ++line_;
      raw = trim(raw);
      if (raw.empty()) continue;
      line = raw;
      number = line_;
      return true;
    }
    return false;
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
};

Error line_error(const std::string& path, std::size_t line, std::string reason) {
  return Error{path, "line " + std::to_string(line), std::move(reason)};
}

// Splits at commas into `fields` (at most fields.size() are kept); returns the field count.
template <std::size_t N>
std::size_t split(std::string_view line, std::array<std::string_view, N>& fields) {
  std::size_t count = 0, start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::string_view field =
        line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    if (count < N) fields[count] = trim(field);
    ++count;
    if (comma == std::string_view::npos) return count;
    start = comma + 1;
  }
}

std::string quoted(std::string_view s) {
  constexpr std::size_t kShown = 40;
  std::string out = "'" + std::string(s.substr(0, kShown));
  if (s.size() > kShown) out += "...";
  return out + "'";
}

// A number field: the whole field must parse; NaN and Inf are refused.
bool parse_double(std::string_view field, double& out, std::string& why) {
  if (field.empty()) {
    why = "is empty";
    return false;
  }
  const char* end = field.data() + field.size();
  const auto result = std::from_chars(field.data(), end, out);
  if (result.ec == std::errc::result_out_of_range) {
    why = "is out of range: " + quoted(field);
    return false;
  }
  if (result.ec != std::errc() || result.ptr != end) {
    why = "is not a number: " + quoted(field);
    return false;
  }
  if (std::isnan(out)) {
    why = "is NaN";
    return false;
  }
  if (std::isinf(out)) {
    why = "is infinite";
    return false;
  }
  return true;
}

template <typename Int>
bool parse_int(std::string_view field, Int& out) {
  const char* end = field.data() + field.size();
  const auto result = std::from_chars(field.data(), end, out);
  return !field.empty() && result.ec == std::errc() && result.ptr == end;
}

void append_float(std::string& out, float v) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, result.ptr);
}

void append_double(std::string& out, double v) {
  char buffer[40];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, result.ptr);
}

template <typename Int>
void append_int(std::string& out, Int v) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, result.ptr);
}

}  // namespace

Expected<Trajectory> parse_trajectory_csv(std::string_view text, const std::string& path) {
  Lines lines(text);
  std::string_view line;
  std::size_t number = 0;
  if (!lines.next(line, number)) {
    return line_error(path, 1,
                      "empty file: expected the header " + std::string(kWorldHeader) + " (world units) or " +
                          std::string(kDeviceHeader) + " (device millimetres)");
  }
  Trajectory out;
  std::array<std::string_view, 4> names{};
  const std::size_t header_fields = split(line, names);
  const auto header_is = [&](std::string_view expected) {
    std::array<std::string_view, 4> want{};
    if (split(expected, want) != header_fields || header_fields != 4) return false;
    for (std::size_t i = 0; i < 4; ++i)
      if (names[i] != want[i]) return false;
    return true;
  };
  if (header_is(kWorldHeader)) {
    out.frame = TrajectoryFrame::kWorld;
  } else if (header_is(kDeviceHeader)) {
    out.frame = TrajectoryFrame::kDevice;
  } else {
    return line_error(path, number,
                      "expected the header " + std::string(kWorldHeader) + " (world units) or " +
                          std::string(kDeviceHeader) + " (device millimetres), got " + quoted(line));
  }
  const std::array<std::string_view, 4> field_names = names;  // the header's own spelling
  std::array<std::string_view, 4> fields{};
  while (lines.next(line, number)) {
    const std::size_t count = split(line, fields);
    if (count != 4) {
      return line_error(path, number,
                        "expected 4 fields (" +
                            std::string(out.frame == TrajectoryFrame::kWorld ? kWorldHeader : kDeviceHeader) +
                            "), got " + std::to_string(count));
    }
    double v[4];
    for (std::size_t i = 0; i < 4; ++i) {
      std::string why;
      if (!parse_double(fields[i], v[i], why)) {
        return line_error(path, number,
                          "field " + std::to_string(i + 1) + " (" + std::string(field_names[i]) + ") " + why);
      }
      // Positions are floats: a finite double beyond float range would become infinite, and
      // interpolating between two near the limit would overflow. 1e30 is far beyond any scene.
      if (i > 0 && std::abs(v[i]) > kMaxTrajectoryCoordinate) {
        return line_error(path, number,
                          "field " + std::to_string(i + 1) + " (" + std::string(field_names[i]) +
                              ") is out of range (|value| > 1e30)");
      }
    }
    if (!out.t_ms.empty() && v[0] < out.t_ms.back()) {
      std::string previous;
      append_double(previous, out.t_ms.back());
      return line_error(path, number, "time goes backwards: t_ms " + std::string(fields[0]) + " after " + previous);
    }
    out.t_ms.push_back(v[0]);
    out.points.emplace_back(static_cast<float>(v[1]), static_cast<float>(v[2]), static_cast<float>(v[3]));
  }
  if (out.t_ms.empty()) return line_error(path, number + 1, "no samples after the header");
  return out;
}

std::vector<std::string> trajectory_warnings(const Trajectory& trajectory, const std::string& path, bool writes_trace) {
  // A mean step under this many ms (over 20 kHz) is no recording at 1 kHz or slower: seconds.
  constexpr double kSecondsLikeStepMs = 0.05;
  constexpr std::uint64_t kLargeTraceBytes = std::uint64_t{1} << 30;
  std::vector<std::string> out;
  const std::size_t n = trajectory.size();
  const double duration = trajectory.duration_ms();
  if (n >= 10 && duration / static_cast<double>(n - 1) < kSecondsLikeStepMs) {
    std::string step, span;
    append_double(step, duration / static_cast<double>(n - 1));
    append_double(span, duration);
    out.push_back(path + ": the times look like seconds: " + std::to_string(n) + " samples over " + span +
                  " ms, one every " + step + " ms; t_ms is in milliseconds");
  }
  if (writes_trace) {
    TraceRow typical;  // full-precision floats, as a real trace has
    typical.tick = static_cast<std::uint64_t>(duration);
    typical.t_ms = duration;
    typical.hip = typical.proxy = typical.force = {-1.2345678f, 2.3456789f, -3.4567891f};
    typical.primitive_kind = PrimitiveKind::kFace;
    typical.primitive_id = 1234567;
    typical.query_ns = 12345;
    std::string row;
    append_trace_row(row, typical);
    const double rows = duration + 1;  // one per 1 kHz tick
    const double bytes = rows * static_cast<double>(row.size());
    if (bytes > static_cast<double>(kLargeTraceBytes)) {
      char gb[32];
      std::snprintf(gb, sizeof gb, "%.1f", bytes / 1e9);
      out.push_back(path + ": the trace of this trajectory would be about " + gb + " GB (" +
                    std::to_string(static_cast<std::uint64_t>(rows)) + " ticks at 1 kHz)");
    }
  }
  return out;
}

Expected<Trajectory> read_trajectory_csv(const std::string& path) {
  Expected<MappedFile> file = MappedFile::open(path);
  if (!file) return file.error();
  const auto bytes = file->bytes();
  return parse_trajectory_csv(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path);
}

Vec3f sample_trajectory(const Trajectory& trajectory, double t_ms, std::size_t* hint) noexcept {
  const std::size_t n = trajectory.t_ms.size();
  if (n == 0) return Vec3f::Zero();
  if (n == 1 || t_ms <= trajectory.t_ms.front()) return trajectory.points.front();
  if (t_ms >= trajectory.t_ms.back()) return trajectory.points.back();
  // Segment i spans [t_i, t_{i+1}); walk from the hint (forward, or back when time went back).
  std::size_t i = hint != nullptr && *hint + 1 < n ? *hint : 0;
  if (trajectory.t_ms[i] > t_ms) i = 0;
  while (i + 1 < n && trajectory.t_ms[i + 1] <= t_ms) ++i;
  if (hint != nullptr) *hint = i;
  const double t0 = trajectory.t_ms[i], t1 = trajectory.t_ms[i + 1];
  const float a = t1 > t0 ? static_cast<float>((t_ms - t0) / (t1 - t0)) : 1.0f;
  return trajectory.points[i] + a * (trajectory.points[i + 1] - trajectory.points[i]);
}

std::string format_trajectory_csv(const Trajectory& trajectory) {
  std::string out(trajectory.frame == TrajectoryFrame::kWorld ? kWorldHeader : kDeviceHeader);
  out += '\n';
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    append_double(out, trajectory.t_ms[i]);
    for (int k = 0; k < 3; ++k) {
      out += ',';
      append_float(out, trajectory.points[i][k]);
    }
    out += '\n';
  }
  return out;
}

const char* trace_csv_header() {
  static const std::string header = std::string(kTraceHeader) + "\n";
  return header.c_str();
}

void append_trace_row(std::string& out, const TraceRow& row) {
  append_int(out, row.tick);
  out += ',';
  append_double(out, row.t_ms);
  for (const auto* v : {&row.hip, &row.proxy, &row.force}) {
    for (float x : *v) {
      out += ',';
      append_float(out, x);
    }
  }
  out += row.contact ? ",1," : ",0,";
  out += to_string(row.primitive_kind);
  out += ',';
  if (row.primitive_id != kInvalidId) append_int(out, row.primitive_id);
  out += ',';
  append_int(out, row.iterations);
  out += ',';
  append_int(out, row.query_ns);
  out += '\n';
}

Expected<std::vector<TraceRow>> parse_trace_csv(std::string_view text, const std::string& path) {
  Lines lines(text);
  std::string_view line;
  std::size_t number = 0;
  if (!lines.next(line, number) || line != kTraceHeader) {
    return line_error(path, number == 0 ? 1 : number, "expected the trace header " + std::string(kTraceHeader));
  }
  std::vector<TraceRow> rows;
  std::array<std::string_view, kTraceFields> f{};
  while (lines.next(line, number)) {
    const std::size_t count = split(line, f);
    if (count != kTraceFields) {
      return line_error(path, number,
                        "expected " + std::to_string(kTraceFields) + " fields, got " + std::to_string(count));
    }
    TraceRow r;
    std::string why;
    double v = 0;
    if (!parse_int(f[0], r.tick)) return line_error(path, number, "field 1 (tick) is not an unsigned integer");
    if (!parse_double(f[1], r.t_ms, why)) return line_error(path, number, "field 2 (t_ms) " + why);
    std::array<float, 9> xyz{};
    for (std::size_t i = 0; i < 9; ++i) {
      if (!parse_double(f[2 + i], v, why))
        return line_error(path, number, "field " + std::to_string(3 + i) + " " + why);
      xyz[i] = static_cast<float>(v);
    }
    for (int k = 0; k < 3; ++k) {
      r.hip[static_cast<std::size_t>(k)] = xyz[static_cast<std::size_t>(k)];
      r.proxy[static_cast<std::size_t>(k)] = xyz[static_cast<std::size_t>(3 + k)];
      r.force[static_cast<std::size_t>(k)] = xyz[static_cast<std::size_t>(6 + k)];
    }
    if (f[11] != "0" && f[11] != "1") return line_error(path, number, "field 12 (contact) must be 0 or 1");
    r.contact = f[11] == "1";
    bool kind_ok = false;
    for (PrimitiveKind k : {PrimitiveKind::kNone, PrimitiveKind::kFace, PrimitiveKind::kEdge, PrimitiveKind::kVertex}) {
      if (f[12] == to_string(k)) {
        r.primitive_kind = k;
        kind_ok = true;
      }
    }
    if (!kind_ok) return line_error(path, number, "field 13 (primitive_kind) must be none, face, edge or vertex");
    if (f[13].empty()) {
      r.primitive_id = kInvalidId;
    } else if (!parse_int(f[13], r.primitive_id)) {
      return line_error(path, number, "field 14 (primitive_id) is not an unsigned integer");
    }
    if (!parse_int(f[14], r.iterations))
      return line_error(path, number, "field 15 (iterations) is not an unsigned integer");
    if (!parse_int(f[15], r.query_ns))
      return line_error(path, number, "field 16 (query_ns) is not an unsigned integer");
    rows.push_back(r);
  }
  return rows;
}

Expected<std::vector<TraceRow>> read_trace_csv(const std::string& path) {
  Expected<MappedFile> file = MappedFile::open(path);
  if (!file) return file.error();
  const auto bytes = file->bytes();
  return parse_trace_csv(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path);
}

}  // namespace tangible
