// An output sink that hands each step's outputs to a second thread, which writes
// them into another sink: the filling, serialising and publishing of the messages
// then run beside the physics thread instead of inside its step loop.
//
// Every output reaches the inner sink, whole and in step order (nothing is dropped):
// the handover is a small ring of copies, and write() waits while the ring is full,
// so a publisher that cannot keep up slows the physics thread (the pacer then sees
// real time lost) instead of piling up memory. finish() and the destructor drain
// the ring first.
//
// The copies keep VehicleOutput's model pointers: the inner sink reads only the
// models' covariances (set at construction, never written after), while the physics
// thread advances their random generators, so the two threads touch different data.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <thread>
#include <vector>

#include "quadcopter_sim/ros/sinks/output_sink.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
class ThreadedSink : public OutputSink
{
 public:
  /// `inner` must outlive this sink. `depth` outputs can wait in the ring (at least 1).
  explicit ThreadedSink(OutputSink* inner, std::size_t depth = 4);
  ~ThreadedSink() override;
  ThreadedSink(const ThreadedSink&) = delete;
  ThreadedSink& operator=(const ThreadedSink&) = delete;

  /// Copies the outputs into the ring (waiting while it is full) and returns. One
  /// thread writes (the physics thread).
  void write(const StepOutput& outputs) override;
  /// Waits until every output written so far has been written into the inner sink,
  /// then finishes the inner sink.
  void finish() override;
  /// Waits until every output written so far has been written into the inner sink.
  void drain();

  /// Outputs written into the inner sink so far.
  std::size_t written() const;
  /// Times write() found the ring full and waited.
  std::size_t waits() const;

 private:
  void run();

  OutputSink* inner_;
  std::vector<StepOutput> ring_;
  std::size_t head_ = 0;   ///< the next slot the writer thread takes
  std::size_t count_ = 0;  ///< filled slots from head_ (the one being written counts until it is done)
  bool stop_ = false;
  std::size_t written_ = 0;
  std::size_t waits_ = 0;
  mutable std::mutex mutex_;
  std::condition_variable filled_;  ///< a slot was filled, or stop_
  std::condition_variable freed_;   ///< a slot was freed
  std::thread thread_;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
