#pragma once
/// @file
/// Whole-plan checking: walk the subgoals in order; at each, stand at the object point's stance, and for
/// every tuple sample P^(t), check the tuple with the rules, then apply the update (docs/rules.md).

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/hand_state.hpp>
#include <bimanual/core/plan.hpp>
#include <bimanual/core/sampling.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/core/violation.hpp>
#include <bimanual/planning/rules.hpp>
#include <bimanual/planning/update.hpp>

#include <cstddef>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace bimanual {

/// Per-call options of plan checking.
struct CheckOptions {
  bool stop_at_first_violation = false; ///< stop after the first tuple that has any violation
  UpdateOptions update;                 ///< parameters of the state update between tuples
};

/// What a walk did.
struct CheckSummary {
  std::size_t tuples_checked = 0; ///< tuples judged (all of them unless the walk stopped early)
  std::size_t violations = 0;     ///< violations reported
  bool stopped_early = false;     ///< true when `stop_at_first_violation` ended the walk
};

/// A walk through a plan, one subgoal at a time, carrying the scene, the hand state and the agent's pose.
/// It is a value: copy it to try a candidate subgoal without changing the original.
class PlanWalk {
 public:
  /// Starts at the scene's initial state: both hands as the scene says, the agent at its start pose.
  explicit PlanWalk(Scene scene, CheckOptions options = {})
      : scene_(std::move(scene)), hands_(initial_hand_state(scene_)), pose_(scene_.agent), options_(options) {}

  /// Starts from a given scene and hand state, with the agent at `pose`.
  PlanWalk(Scene scene, HandState hands, const Pose& pose, CheckOptions options = {})
      : scene_(std::move(scene)), hands_(std::move(hands)), pose_(pose), options_(options) {}

  /// Checks and applies subgoal `sg`: moves to its stance, then for each tuple samples, checks and updates.
  /// A subgoal whose object point the scene lacks gets one `unknown_point` (hand both) at its first tuple's
  /// index, and its tuples are judged from where the agent stands. Returns the number of violations.
  template <class Sink>
  std::size_t step(const Subgoal& sg, Sink&& sink) {
    static_assert(ViolationSink<Sink>,
                  "bimanual::PlanWalk::step: the sink must be callable as sink(bimanual::Violation&&), e.g. a "
                  "lambda taking `const bimanual::Violation&`");
    std::size_t found = 0;
    if (stopped_) return 0;
    bool pending_unknown = false;
    if (const ObjectPoint* op = scene_.find_object_point(sg.object_point))
      pose_ = stance_at(*op, scene_.agent, scene_.body);
    else
      pending_unknown = true;
    if (pending_unknown && sg.tuples.empty()) {
      report_unknown(sg, sink);
      ++found;
      if (options_.stop_at_first_violation) stopped_ = true;
      return found;
    }
    for (const BimanualTuple& t : sg.tuples) {
      std::size_t here = 0;
      if (pending_unknown) {
        report_unknown(sg, sink);
        pending_unknown = false;
        ++here;
      }
      sample_points(scene_, hands_, pose_, sample_);
      here += check_tuple(scene_, hands_, sample_, t, next_tuple_, sink);
      apply(scene_, hands_, t, pose_, options_.update);
      ++next_tuple_;
      ++checked_;
      found += here;
      if (here && options_.stop_at_first_violation) {
        stopped_ = true;
        break;
      }
    }
    return found;
  }

  /// Checks and applies `sg`, returning its violations.
  [[nodiscard]] std::vector<Violation> step(const Subgoal& sg) {
    std::vector<Violation> out;
    step(sg, detail::vector_sink{&out});
    return out;
  }

  /// The scene as the walk has updated it (positions and status text).
  [[nodiscard]] const Scene& scene() const noexcept { return scene_; }
  /// The hand state now.
  [[nodiscard]] const HandState& hands() const noexcept { return hands_; }
  /// Where the agent stands now.
  [[nodiscard]] const Pose& pose() const noexcept { return pose_; }
  /// The index the next tuple gets (the number of tuples walked so far).
  [[nodiscard]] std::size_t next_tuple() const noexcept { return next_tuple_; }
  /// How many tuples have been checked.
  [[nodiscard]] std::size_t tuples_checked() const noexcept { return checked_; }
  /// True once `stop_at_first_violation` has ended the walk; later steps do nothing.
  [[nodiscard]] bool stopped() const noexcept { return stopped_; }

 private:
  template <class Sink>
  void report_unknown(const Subgoal& sg, Sink& sink) {
    std::invoke(sink, Violation{next_tuple_, Who::both, ViolationCode::unknown_point,
                                "the subgoal \"" + sg.goal + "\" names object point " + std::to_string(sg.object_point) +
                                    ", which the scene does not have; its tuples are judged from where the agent "
                                    "stands"});
  }

  Scene scene_;
  HandState hands_;
  Pose pose_;
  CheckOptions options_;
  std::vector<SampledPoint> sample_;
  std::size_t next_tuple_ = 0;
  std::size_t checked_ = 0;
  bool stopped_ = false;
};

/// Checks a whole plan from the scene's initial state, reporting every violation to `sink` in tuple order.
template <class Sink>
  requires(!std::is_same_v<std::remove_cvref_t<Sink>, CheckOptions>)
CheckSummary check_plan(const Scene& scene, const Plan& plan, Sink&& sink, const CheckOptions& options = {}) {
  static_assert(ViolationSink<Sink>,
                "bimanual::check_plan: the sink must be callable as sink(bimanual::Violation&&), e.g. a lambda "
                "taking `const bimanual::Violation&`");
  PlanWalk walk(scene, options);
  CheckSummary summary;
  for (const Subgoal& sg : plan.subgoals) {
    summary.violations += walk.step(sg, sink);
    if (walk.stopped()) break;
  }
  summary.tuples_checked = walk.tuples_checked();
  summary.stopped_early = walk.stopped() && walk.tuples_checked() < plan.operations();
  return summary;
}

/// Checks a whole plan and returns its violations in tuple order (empty when the plan is valid).
[[nodiscard]] inline std::vector<Violation> check_plan(const Scene& scene, const Plan& plan,
                                                       const CheckOptions& options = {}) {
  std::vector<Violation> out;
  check_plan(scene, plan, detail::vector_sink{&out}, options);
  return out;
}

} // namespace bimanual
