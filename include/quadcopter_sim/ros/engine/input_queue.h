// The engine's input queue: callback threads only push (the step an input takes
// effect at, the input); the physics thread alone drains it and applies the inputs
// between its steps, so no callback ever integrates physics. Pure C++ (no ROS), so it
// is unit-tested without a master (test/ros/test_engine_units.cpp).
//
// Steps are counted as the engine counts them: "step s" is the moment when s physics
// steps have been integrated, so an input at step s acts from physics step s + 1 on.
// The physics thread integrates in batches (up to the next step with an output due):
// commit(target) hands it every input of a step before `target` and from then on
// every push is stamped `target` or later, so an input can never be stamped with a
// step the physics thread has already passed.
#pragma once

#include <algorithm>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <iterator>
#include <mutex>
#include <utility>
#include <vector>

namespace quadcopter_sim
{
namespace ros_adapter
{
template <class Input>
class InputQueue
{
 public:
  struct Entry
  {
    std::uint64_t step;  ///< the input takes effect when this many steps are done
    Input input;
  };

  /// Callback threads: queues `input`. `stamp(input, open)` is called under the queue's
  /// lock with the first step the physics thread has not committed yet and returns the
  /// step the input takes effect at (a smaller value is raised to `open`); whatever
  /// state it reads or changes is thus guarded by the queue's lock. With `wake`, the
  /// physics thread is woken (a service waiting for its reply, a lockstep command);
  /// otherwise the input waits until the physics thread wakes for its schedule.
  /// Inputs of the same step keep the order of their pushes. Returns the step.
  template <class Stamp>
  std::uint64_t push(Input input, Stamp&& stamp, bool wake)
  {
    std::uint64_t step = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      step = std::max<std::uint64_t>(stamp(static_cast<const Input&>(input), open_), open_);
      const auto at = std::upper_bound(entries_.begin(), entries_.end(), step,
                                       [](std::uint64_t s, const Entry& e) { return s < e.step; });
      entries_.insert(at, Entry { step, std::move(input) });
      if (wake)
        woken_ = true;
    }
    if (wake)
      wake_.notify_one();
    return step;
  }

  /// The same, taking effect as soon as possible (at the first open step).
  std::uint64_t push(Input input, bool wake)
  {
    return push(std::move(input), [](const Input&, std::uint64_t open) { return open; }, wake);
  }

  /// Physics thread: it will now integrate the steps up to `target`. Appends every
  /// input of a step before `target` to `out` (in step order) and stamps later pushes
  /// `target` or later. `target` never decreases.
  void commit(std::uint64_t target, std::vector<Entry>* out)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    open_ = std::max(open_, target);
    moveBefore(target, out);
  }

  /// Physics thread: appends every input of a step up to and including `step` (the
  /// steps done) to `out`, e.g. while paused or idle; the open step stays.
  void take(std::uint64_t step, std::vector<Entry>* out)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    moveBefore(step + 1, out);
  }

  /// Physics thread: it stopped at `step`, before the target it had committed (a
  /// pause): every queued input of a later step, and every later push, takes effect
  /// at `step` instead. Nothing happens when `step` is not before the open step.
  void rewind(std::uint64_t step)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (step >= open_)
      return;
    open_ = step;
    for (Entry& e : entries_)
      e.step = std::min(e.step, step);  // still sorted: the order of the pushes is kept
  }

  /// Physics thread: waits until `deadline` or until woken (notify(), or a push
  /// with `wake`); returns true when woken. A wake-up that came while it was not
  /// waiting is not lost: the next wait returns at once.
  template <class TimePoint>
  bool waitUntil(const TimePoint& deadline)
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (TimePoint::clock::now() >= deadline)
    {
      // Late already (faster than real time, catching up): no wait, so no futex call
      // and no unlocking; the same answer as wait_until would give. At a high
      // real-time factor this is most wake-ups (docs/benchmarks.md, own recording).
      const bool woken = woken_;
      woken_ = false;
      return woken;
    }
    const bool woken = wake_.wait_until(lock, deadline, [this] { return woken_; });
    woken_ = false;
    return woken;
  }

  /// Wakes the physics thread (stop, a new /clock, unpause).
  void notify()
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      woken_ = true;
    }
    wake_.notify_one();
  }

  /// Runs `f` under the queue's lock (for the pacers' state that pushes read).
  template <class F>
  auto locked(F&& f) -> decltype(f())
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return f();
  }

  /// Removes the queued inputs for which `pred(entry)` holds; returns them in `out`.
  template <class Pred>
  void removeIf(Pred&& pred, std::vector<Entry>* out)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto keep = std::stable_partition(entries_.begin(), entries_.end(), [&](const Entry& e) { return !pred(e); });
    std::move(keep, entries_.end(), std::back_inserter(*out));
    entries_.erase(keep, entries_.end());
  }

  /// Physics thread: takes the queued inputs for which `pred(entry)` holds out, after
  /// `more` (inputs taken out before, of earlier steps), lets `restamp(entries)` give
  /// each its new step, and queues them again (no earlier than the open step, those of
  /// one step in their order); all under one lock, so that the state of a pacer that
  /// the stamps read changes together with the queue.
  template <class Pred, class Restamp>
  void restampIf(Pred&& pred, std::vector<Entry> more, Restamp&& restamp)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto keep = std::stable_partition(entries_.begin(), entries_.end(), [&](const Entry& e) { return !pred(e); });
    std::move(keep, entries_.end(), std::back_inserter(more));
    entries_.erase(keep, entries_.end());
    restamp(more);
    for (Entry& e : more)
    {
      e.step = std::max(e.step, open_);
      const auto at = std::upper_bound(entries_.begin(), entries_.end(), e.step,
                                       [](std::uint64_t s, const Entry& x) { return s < x.step; });
      entries_.insert(at, std::move(e));
    }
  }

  /// The first step not yet committed.
  std::uint64_t open() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return open_;
  }

  std::size_t size() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return entries_.size();
  }

 private:
  void moveBefore(std::uint64_t end, std::vector<Entry>* out)
  {
    auto it = entries_.begin();
    while (it != entries_.end() && it->step < end)
      ++it;
    std::move(entries_.begin(), it, std::back_inserter(*out));
    entries_.erase(entries_.begin(), it);
  }

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Entry> entries_;  ///< sorted by step; pushes of one step in order
  std::uint64_t open_ = 0;     ///< the first step not yet committed
  bool woken_ = false;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
