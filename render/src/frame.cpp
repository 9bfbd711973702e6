// Running a frame's passes with CPU clocks, GL_TIME_ELAPSED queries and debug groups.
#include "probekit/render/frame.h"

#include <chrono>

#include <epoxy/gl.h>

namespace probekit::render {
namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void Frame::add(std::unique_ptr<Pass> pass) {
  passes_.push_back(std::move(pass));
  // One timestamp before the first pass and one after each.
  if (timer_queries_) {
    while (queries_.size() < passes_.size() + 1) queries_.push_back(create_query(GL_TIMESTAMP));
  }
}

Result<FrameTimings> Frame::render(TargetSet& targets) {
  const auto frame_start = std::chrono::steady_clock::now();
  FrameTimings timings;
  for (std::size_t i = 0; i < passes_.size(); ++i) {
    const std::string name = passes_[i]->name();
    glPushDebugGroup(GL_DEBUG_SOURCE_APPLICATION, static_cast<GLuint>(i), static_cast<GLsizei>(name.size()),
                     name.c_str());
    if (timer_queries_ && i == 0) glQueryCounter(queries_[0].get(), GL_TIMESTAMP);
    const auto start = std::chrono::steady_clock::now();
    Status status = passes_[i]->run(targets);
    const double cpu = ms_since(start);
    if (timer_queries_) glQueryCounter(queries_[i + 1].get(), GL_TIMESTAMP);
    glPopDebugGroup();
    if (!status) return status.error();
    timings.passes.push_back({name, cpu, std::nullopt});
  }
  if (timer_queries_) {
    std::vector<GLuint64> stamps(passes_.size() + 1, 0);
    for (std::size_t i = 0; i < stamps.size(); ++i) {
      glGetQueryObjectui64v(queries_[i].get(), GL_QUERY_RESULT, &stamps[i]);  // waits for the GPU
    }
    timings.cpu_ms = ms_since(frame_start);
    // Timestamps that go backwards or span more than the frame's own wall time are not
    // believable; the frame then reports no GPU times rather than wrong ones.
    for (std::size_t i = 0; i + 1 < stamps.size(); ++i) {
      if (stamps[i + 1] < stamps[i]) return timings;
    }
    if (static_cast<double>(stamps.back() - stamps.front()) * 1e-6 > timings.cpu_ms) return timings;
    for (std::size_t i = 0; i < passes_.size(); ++i) {
      timings.passes[i].gpu_ms = static_cast<double>(stamps[i + 1] - stamps[i]) * 1e-6;
    }
    timings.gpu_ms = static_cast<double>(stamps.back() - stamps.front()) * 1e-6;
  } else {
    glFinish();
  }
  timings.cpu_ms = ms_since(frame_start);
  return timings;
}

}  // namespace probekit::render
