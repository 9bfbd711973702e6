// The frame as a sequence of named passes over a TargetSet.
//
// A pass is an object with a name and a run() that reads and writes targets by name; the frame
// runs its passes in the order they were added, each inside a KHR_debug group of its name (so a
// GL debugger shows the structure) and between CPU clock readings and, where the driver has
// them, GPU timestamps (glQueryCounter(GL_TIMESTAMP) before the first pass and after each). Later passes (shadow maps
// before the scene, post-processing after it) join by being added at their place; nothing else changes.
//
// Timings: cpu_ms is the time run() took on the calling thread (submission, and on llvmpipe
// whatever the driver did synchronously); gpu_ms is the GPU time between the timestamps around
// the pass. Timestamps rather than GL_TIME_ELAPSED queries: they need no begin/end pair per
// pass (so passes may nest their own queries later), and on llvmpipe 22.3.6 the first pass's
// TIME_ELAPSED query reported about the machine's uptime (docs/rendering.md). Timestamps that
// go backwards or span more than the frame's wall time are dropped (gpu_ms stays empty).
// render() waits for the GPU results at the end of the frame (one frame, no ring of queries
// yet), so it suits tests, reports and offline rendering rather than a real-time loop.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "probekit/render/gl_object.h"
#include "probekit/render/targets.h"
#include "probekit/runtime/core/error.h"

namespace probekit::render {

class Pass {
 public:
  virtual ~Pass() = default;
  virtual std::string name() const = 0;
  // Creates what the pass writes (TargetSet::ensure) and draws. Errors stop the frame.
  virtual Status run(TargetSet& targets) = 0;
};

struct PassTiming {
  std::string name;
  double cpu_ms = 0.0;
  std::optional<double> gpu_ms;  // empty where the driver has no timer queries
};

struct FrameTimings {
  std::vector<PassTiming> passes;
  double cpu_ms = 0.0;           // the whole frame, including the wait for the GPU
  std::optional<double> gpu_ms;  // first timestamp to last
};

class Frame {
 public:
  // timer_queries: use GL_TIMESTAMP queries (GlInfo::timer_queries says whether the driver has them).
  explicit Frame(bool timer_queries) : timer_queries_(timer_queries) {}
  void add(std::unique_ptr<Pass> pass);
  std::size_t pass_count() const { return passes_.size(); }
  Pass& pass(std::size_t i) { return *passes_[i]; }

  // Runs every pass in order, waits for the GPU, returns the timings.
  Result<FrameTimings> render(TargetSet& targets);

 private:
  bool timer_queries_;
  std::vector<std::unique_ptr<Pass>> passes_;
  std::vector<GlObject> queries_;  // timestamps: one before the first pass, one after each
};

}  // namespace probekit::render
