#include "tangible/haptics/trace_writer.h"

#include <chrono>
#include <vector>

#include "tangible/core/file_io.h"

namespace tangible {
namespace {
Vec3f vec(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }
constexpr std::size_t kBatch = 1024;
}  // namespace

TraceWriter::TraceWriter(SpscRing<TraceSample>& ring, TraceWriterOptions options)
    : ring_(ring), options_(std::move(options)) {}

TraceWriter::~TraceWriter() { (void)finish(); }

void TraceWriter::start() {
  if (thread_.joinable() || finished_) return;
  thread_ = std::thread([this] { run(); });
}

Status TraceWriter::finish() {
  if (finished_) return status_;
  if (!thread_.joinable()) start();  // never started: drain what there is now
  finish_requested_.store(true, std::memory_order_release);
  thread_.join();
  finished_ = true;
  return status_;
}

void TraceWriter::judge(const TraceSample& s) {
  ++summary_.samples;
  if (s.row.contact) ++summary_.contact_ticks;
  if (s.generation != 0) summary_.query_ns.record(s.row.query_ns);
  if (have_previous_ && s.row.tick != previous_.row.tick + 1) ++summary_.gaps;
  const bool comparable = have_previous_ && s.row.tick == previous_.row.tick + 1 &&
                          s.generation == previous_.generation && s.generation != 0;
  if (comparable && options_.oracle != nullptr) {
    ++summary_.judged_ticks;
    if (options_.oracle->is_pop_through(vec(previous_.row.proxy), vec(s.row.hip), s.row.contact, vec(s.row.proxy))) {
      if (summary_.pop_throughs == 0) summary_.first_pop_through_tick = s.row.tick;
      ++summary_.pop_throughs;
    }
  }
  previous_ = s;
  have_previous_ = true;
}

// Drains until finish() was asked and the ring is empty; rows go to `out` when given.
Status TraceWriter::drain_into(std::string* text, FileWriter* out) {
  std::vector<TraceSample> batch(kBatch);
  while (true) {
    const bool last_round = finish_requested_.load(std::memory_order_acquire);
    std::size_t n;
    bool any = false;
    while ((n = ring_.pop(std::span<TraceSample>(batch))) > 0) {
      any = true;
      for (std::size_t i = 0; i < n; ++i) {
        judge(batch[i]);
        if (text != nullptr) append_trace_row(*text, batch[i].row);
      }
      if (out != nullptr && text->size() > (1u << 16)) {
        out->write(*text);
        text->clear();
      }
    }
    if (last_round) break;  // the producer stopped before we looked: the ring is now empty
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(options_.poll_ms));
  }
  if (out != nullptr && !text->empty()) out->write(*text);
  return {};
}

void TraceWriter::run() {
  if (options_.path.empty()) {
    status_ = drain_into(nullptr, nullptr);
    return;
  }
  status_ = write_file_atomic(options_.path, [this](FileWriter& out) {
    std::string text = trace_csv_header();
    text.reserve(1u << 17);
    return drain_into(&text, &out);
  });
  // The file could not be written: keep draining (the error is kept) so the loop loses nothing.
  if (!status_) (void)drain_into(nullptr, nullptr);
}

}  // namespace tangible
