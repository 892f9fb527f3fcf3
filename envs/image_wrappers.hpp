// Observation wrappers for image envs (an H x W x C Box of byte values, HWC: CarRacing-v3), in
// Gymnasium's order of application, to make pixel studies affordable:
//
//   frame_skip k    each agent step repeats the action on k env frames and sums their rewards,
//                   stopping early at termination or truncation (Gymnasium has no wrapper for
//                   it outside Atari's MaxAndSkip; this one does not max-pool)
//   grayscale       0.299 R + 0.587 G + 0.114 B rounded to an integer (OpenCV's RGB2GRAY,
//                   which Gymnasium's GrayscaleObservation calls), keeping a channel axis of 1
//   resize S        S x S by area averaging (OpenCV's INTER_AREA, which ResizeObservation
//                   calls, for an integer or fractional shrink), rounded to an integer
//   frame_stack n   the last n processed frames along the channel axis, oldest first (H x W x
//                   C*n: Gymnasium's FrameStackObservation stacks on a new leading axis; a conv
//                   torso reads channels last); at reset all n are the reset frame
//                   (FrameStackObservation's padding_type "reset")
//
// The inner env keeps its own TimeLimit (max_episode_steps counts env frames, as Gymnasium
// registers it); the wrapper's episode ends when the inner one does. The wrapper's generator is
// the inner env's (reset(seed) and reset_from reach it), so a checkpoint's action replay
// rebuilds a wrapped env as it does the env itself. Not bit-compatible with OpenCV: the
// resize's rounding may differ by one at a pixel (no test compares them; the wrappers are a
// study's choice, not part of the fidelity tests).
#pragma once
#include <memory>
#include <vector>

#include "envs/env.hpp"

namespace erts::envs {

struct ImageWrapperConfig {
  int frame_skip = 1;
  bool grayscale = false;
  int resize = 0;  // 0: keep the size
  int frame_stack = 1;
  bool active() const { return frame_skip != 1 || grayscale || resize != 0 || frame_stack != 1; }
};

class ImageObsWrapper final : public Env {
 public:
  // Throws std::invalid_argument when the inner env's observation is not an H x W x C Box.
  ImageObsWrapper(std::unique_ptr<Env> inner, const ImageWrapperConfig& cfg);
  const Env& inner() const { return *inner_; }

 protected:
  void do_reset(rng::Generator& np_random, std::span<float> obs) override;
  StepResult do_step_discrete(int a, std::span<float> obs) override;
  StepResult do_step_continuous(std::span<const float> a, std::span<float> obs) override;

 private:
  template <class Step>
  StepResult repeat(Step&& step, std::span<float> obs);
  void process(bool reset, std::span<float> obs);  // raw_ -> one frame -> the stack -> obs

  std::unique_ptr<Env> inner_;
  ImageWrapperConfig cfg_;
  int h_ = 0, w_ = 0, c_ = 0, oh_ = 0, ow_ = 0, oc_ = 0;  // inner frame; one processed frame
  std::vector<float> raw_, gray_, frame_, stack_;
};

}  // namespace erts::envs
