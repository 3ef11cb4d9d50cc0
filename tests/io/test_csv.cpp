// Trajectory and trace CSV: strict reading with one clear error line, and exact round trips.
#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "tangible/io/csv.h"

namespace tangible {
namespace {

std::string error_of(const std::string& text) {
  Expected<Trajectory> t = parse_trajectory_csv(text, "T.csv");
  return t ? std::string("no error") : t.error().message();
}

TEST(TrajectoryCsv, ReadsWorldHeaderAndRows) {
  Expected<Trajectory> t = parse_trajectory_csv("t_ms,x,y,z\n0,1,2,3\n1.5, -1e-3 ,2.5,0\r\n\n2,4,5,6\n");
  ASSERT_TRUE(t) << t.error().message();
  EXPECT_EQ(t->frame, TrajectoryFrame::kWorld);
  ASSERT_EQ(t->size(), 3u);
  EXPECT_DOUBLE_EQ(t->t_ms[1], 1.5);
  EXPECT_FLOAT_EQ(t->points[1].x(), -1e-3f);
  EXPECT_FLOAT_EQ(t->points[2].z(), 6.0f);
  EXPECT_DOUBLE_EQ(t->duration_ms(), 2.0);
}

TEST(TrajectoryCsv, ReadsDeviceHeader) {
  Expected<Trajectory> t = parse_trajectory_csv("t_ms,dx_mm,dy_mm,dz_mm\n0,1,2,3\n");
  ASSERT_TRUE(t);
  EXPECT_EQ(t->frame, TrajectoryFrame::kDevice);
}

TEST(TrajectoryCsv, BadHeaderNamesFileAndLine) {
  EXPECT_EQ(error_of("time,x,y,z\n0,1,2,3\n"),
            "T.csv: line 1: expected the header t_ms,x,y,z (world units) or t_ms,dx_mm,dy_mm,dz_mm (device "
            "millimetres), got 'time,x,y,z'");
}

TEST(TrajectoryCsv, NonNumericFieldIsAnError) {
  EXPECT_EQ(error_of("t_ms,x,y,z\n0,1,2,3\n1,1,abc,3\n"), "T.csv: line 3: field 3 (y) is not a number: 'abc'");
}

TEST(TrajectoryCsv, NanAndInfAreErrors) {
  EXPECT_EQ(error_of("t_ms,x,y,z\n0,nan,2,3\n"), "T.csv: line 2: field 2 (x) is NaN");
  EXPECT_EQ(error_of("t_ms,x,y,z\n0,1,2,-inf\n"), "T.csv: line 2: field 4 (z) is infinite");
}

TEST(TrajectoryCsv, MissingFieldIsAnError) {
  EXPECT_EQ(error_of("t_ms,x,y,z\n0,1,2\n"), "T.csv: line 2: expected 4 fields (t_ms,x,y,z), got 3");
  EXPECT_EQ(error_of("t_ms,x,y,z\n0,1,,3\n"), "T.csv: line 2: field 3 (y) is empty");
}

TEST(TrajectoryCsv, TimeGoingBackwardsIsAnError) {
  EXPECT_EQ(error_of("t_ms,x,y,z\n0,0,0,0\n5,0,0,0\n4.5,0,0,0\n"),
            "T.csv: line 4: time goes backwards: t_ms 4.5 after 5");
}

TEST(TrajectoryCsv, EqualTimesAreAllowed) { EXPECT_EQ(error_of("t_ms,x,y,z\n0,0,0,0\n0,1,0,0\n"), "no error"); }

TEST(TrajectoryCsv, EmptyFileAndHeaderOnlyAreErrors) {
  EXPECT_NE(error_of("").find("T.csv: line 1: empty file"), std::string::npos);
  EXPECT_EQ(error_of("t_ms,x,y,z\n"), "T.csv: line 2: no samples after the header");
}

TEST(TrajectoryWarnings, TimesThatLookLikeSecondsAreNamed) {
  Trajectory seconds, millis;
  for (int i = 0; i <= 2000; ++i) {  // 2 s at 1 kHz, written in seconds, then in milliseconds
    seconds.t_ms.push_back(i * 0.001);
    millis.t_ms.push_back(i * 1.0);
    seconds.points.emplace_back(0.0f, 0.0f, 0.0f);
    millis.points.emplace_back(0.0f, 0.0f, 0.0f);
  }
  const std::vector<std::string> said = trajectory_warnings(seconds, "press.csv", false);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0],
            "press.csv: the times look like seconds: 2001 samples over 2 ms, one every 0.001 ms; "
            "t_ms is in milliseconds");
  EXPECT_TRUE(trajectory_warnings(millis, "press.csv", true).empty());
}

TEST(TrajectoryWarnings, ATraceOverOneGigabyteIsAnnounced) {
  Trajectory t;
  t.t_ms = {0.0, 3.0 * 3600 * 1000};  // three hours
  t.points = {Vec3f::Zero(), Vec3f::Zero()};
  EXPECT_TRUE(trajectory_warnings(t, "long.csv", false).empty());
  const std::vector<std::string> said = trajectory_warnings(t, "long.csv", true);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0].find("long.csv: the trace of this trajectory would be about "), 0u) << said[0];
  EXPECT_NE(said[0].find(" GB (10800001 ticks at 1 kHz)"), std::string::npos) << said[0];
  t.t_ms = {0.0, 60.0 * 1000};  // a minute: no warning
  EXPECT_TRUE(trajectory_warnings(t, "short.csv", true).empty());
}

TEST(TrajectoryCsv, MissingFileNamesThePath) {
  Expected<Trajectory> t = read_trajectory_csv("/nonexistent/T.csv");
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message().find("/nonexistent/T.csv"), std::string::npos);
}

TEST(TrajectoryCsv, SampleInterpolatesAndClamps) {
  Expected<Trajectory> t = parse_trajectory_csv("t_ms,x,y,z\n0,0,0,0\n10,10,0,0\n20,10,20,0\n");
  ASSERT_TRUE(t);
  std::size_t hint = 0;
  EXPECT_FLOAT_EQ(sample_trajectory(*t, -5, &hint).x(), 0.0f);
  EXPECT_FLOAT_EQ(sample_trajectory(*t, 2.5, &hint).x(), 2.5f);
  EXPECT_FLOAT_EQ(sample_trajectory(*t, 15, &hint).y(), 10.0f);
  EXPECT_FLOAT_EQ(sample_trajectory(*t, 3, &hint).x(), 3.0f);  // back in time from the hint
  EXPECT_FLOAT_EQ(sample_trajectory(*t, 99, &hint).y(), 20.0f);
}

TEST(TrajectoryCsv, FormatRoundTripsExactly) {
  Trajectory t;
  t.frame = TrajectoryFrame::kDevice;
  for (int i = 0; i < 50; ++i) {
    t.t_ms.push_back(0.37 * i);
    t.points.emplace_back(0.1f * static_cast<float>(i), -1.0f / static_cast<float>(i + 3),
                          1e-7f * static_cast<float>(i));
  }
  Expected<Trajectory> back = parse_trajectory_csv(format_trajectory_csv(t));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->frame, TrajectoryFrame::kDevice);
  EXPECT_EQ(back->t_ms, t.t_ms);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_EQ(back->points[i], t.points[i]);
}

TEST(TraceCsv, HeaderIsTheContract) {
  EXPECT_STREQ(trace_csv_header(),
               "tick,t_ms,hip_x,hip_y,hip_z,proxy_x,proxy_y,proxy_z,fx,fy,fz,contact,primitive_kind,primitive_id,"
               "iterations,query_ns\n");
}

TEST(TraceCsv, RowFormatsEveryField) {
  TraceRow r;
  r.tick = 7;
  r.t_ms = 7.5;
  r.hip = {1, 2, 3};
  r.proxy = {1, 2, 0.5f};
  r.force = {0, 0, 1.25f};
  r.contact = true;
  r.primitive_kind = PrimitiveKind::kEdge;
  r.primitive_id = 42;
  r.iterations = 3;
  r.query_ns = 812;
  std::string out;
  append_trace_row(out, r);
  EXPECT_EQ(out, "7,7.5,1,2,3,1,2,0.5,0,0,1.25,1,edge,42,3,812\n");
  out.clear();
  append_trace_row(out, TraceRow{});
  EXPECT_EQ(out, "0,0,0,0,0,0,0,0,0,0,0,0,none,,0,0\n");
}

TEST(TraceCsv, ParseRoundTripsRows) {
  std::string text = trace_csv_header();
  std::vector<TraceRow> rows;
  for (std::uint32_t i = 0; i < 20; ++i) {
    TraceRow r;
    r.tick = i;
    r.t_ms = i * 1.0;
    r.hip = {0.1f * static_cast<float>(i), 1.0f / 3.0f, -2};
    r.proxy = r.hip;
    r.contact = i % 3 == 0;
    r.primitive_kind = r.contact ? PrimitiveKind::kFace : PrimitiveKind::kNone;
    r.primitive_id = r.contact ? i * 11 : kInvalidId;
    r.query_ns = 100 + i;
    rows.push_back(r);
    append_trace_row(text, r);
  }
  Expected<std::vector<TraceRow>> back = parse_trace_csv(text);
  ASSERT_TRUE(back) << back.error().message();
  ASSERT_EQ(back->size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ((*back)[i].hip, rows[i].hip);
    EXPECT_EQ((*back)[i].primitive_id, rows[i].primitive_id);
    EXPECT_EQ((*back)[i].primitive_kind, rows[i].primitive_kind);
    EXPECT_EQ((*back)[i].query_ns, rows[i].query_ns);
  }
}

TEST(TraceCsv, ParseRejectsAnUnknownPrimitiveKind) {
  const std::string text = std::string(trace_csv_header()) + "0,0,0,0,0,0,0,0,0,0,0,1,polygon,3,1,5\n";
  Expected<std::vector<TraceRow>> back = parse_trace_csv(text, "TRACE.csv");
  ASSERT_FALSE(back);
  EXPECT_EQ(back.error().message(), "TRACE.csv: line 2: field 13 (primitive_kind) must be none, face, edge or vertex");
}

}  // namespace
}  // namespace tangible
