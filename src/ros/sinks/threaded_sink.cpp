#include "quadcopter_sim/ros/sinks/threaded_sink.h"

#include <algorithm>
#include <stdexcept>

#ifdef __linux__
#include <sys/prctl.h>
#endif

namespace quadcopter_sim
{
namespace ros_adapter
{
ThreadedSink::ThreadedSink(OutputSink* inner, std::size_t depth) : inner_(inner), ring_(std::max<std::size_t>(depth, 1))
{
  if (!inner_)
    throw std::invalid_argument("the threaded sink needs a sink to write into");
  thread_ = std::thread([this] { run(); });
}

ThreadedSink::~ThreadedSink()
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;  // the writer thread empties the ring before it ends
  }
  filled_.notify_all();
  thread_.join();
}

void ThreadedSink::write(const StepOutput& outputs)
{
  std::unique_lock<std::mutex> lock(mutex_);
  if (count_ == ring_.size())
  {
    ++waits_;
    freed_.wait(lock, [this] { return count_ < ring_.size(); });
  }
  const std::size_t slot = (head_ + count_) % ring_.size();
  // The writer thread never touches a slot outside [head_, head_ + count_), so this
  // slot is ours; the copy reuses its vector's storage after the first round.
  lock.unlock();
  ring_[slot] = outputs;
  lock.lock();
  ++count_;
  lock.unlock();
  filled_.notify_one();
}

void ThreadedSink::run()
{
#ifdef __linux__
  prctl(PR_SET_NAME, "qs_publisher", 0UL, 0UL, 0UL);  // its own line in top -H and perf
#endif
  std::unique_lock<std::mutex> lock(mutex_);
  while (true)
  {
    filled_.wait(lock, [this] { return count_ > 0 || stop_; });
    if (count_ == 0)
      return;  // stop_, and nothing left
    lock.unlock();
    inner_->write(ring_[head_]);
    lock.lock();
    head_ = (head_ + 1) % ring_.size();
    --count_;
    ++written_;
    freed_.notify_all();
  }
}

void ThreadedSink::drain()
{
  std::unique_lock<std::mutex> lock(mutex_);
  freed_.wait(lock, [this] { return count_ == 0; });
}

void ThreadedSink::finish()
{
  drain();
  inner_->finish();
}

std::size_t ThreadedSink::written() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return written_;
}

std::size_t ThreadedSink::waits() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return waits_;
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
