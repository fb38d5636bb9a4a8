#include "quadcopter_sim/ros/interface/named_log.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
constexpr int kLevels = static_cast<int>(ros::console::levels::Count);

/// The log locations of each name, never freed: rosconsole keeps pointers to them.
ros::console::LogLocation* locationsOf(const std::string& logger)
{
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<ros::console::LogLocation[]>> locations;
  std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<ros::console::LogLocation[]>& entry = locations[logger];
  if (!entry)
  {
    entry.reset(new ros::console::LogLocation[kLevels]);
    for (int i = 0; i < kLevels; ++i)
      entry[i] = ros::console::LogLocation { false, false, ros::console::levels::Count, nullptr };
  }
  return entry.get();
}
}  // namespace

NamedLog::NamedLog(const std::string& name) : name_(name.empty() ? "sim" : name)
{
  std::string dotted = name_;
  if (!dotted.empty() && dotted.front() == '/')
    dotted.erase(0, 1);
  std::replace(dotted.begin(), dotted.end(), '/', '.');
  logger_ = std::string(ROSCONSOLE_NAME_PREFIX) + "." + (dotted.empty() ? "sim" : dotted);
  locations_ = locationsOf(logger_);
}

void NamedLog::print(ros::console::Level level, const char* format, va_list args) const
{
  ROSCONSOLE_AUTOINIT;
  ros::console::LogLocation* loc = &locations_[static_cast<int>(level)];
  // What ROSCONSOLE_DEFINE_LOCATION does for a call site, here for a name.
  static std::mutex mutex;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (!loc->initialized_)
      ros::console::initializeLogLocation(loc, logger_, level);
    if (loc->level_ != level)
    {
      ros::console::setLogLocationLevel(loc, level);
      ros::console::checkLogLocationEnabled(loc);
    }
  }
  if (!loc->logger_enabled_)
    return;
  char text[2048];
  std::vsnprintf(text, sizeof(text), format, args);
  ros::console::print(nullptr, loc->logger_, loc->level_, __FILE__, __LINE__, "", "%s", text);
}

#define QUADCOPTER_SIM_NAMED_LOG(method, level) \
  void NamedLog::method(const char* format, ...) const \
  { \
    va_list args; \
    va_start(args, format); \
    print(level, format, args); \
    va_end(args); \
  }
QUADCOPTER_SIM_NAMED_LOG(debug, ros::console::levels::Debug)
QUADCOPTER_SIM_NAMED_LOG(info, ros::console::levels::Info)
QUADCOPTER_SIM_NAMED_LOG(warn, ros::console::levels::Warn)
QUADCOPTER_SIM_NAMED_LOG(error, ros::console::levels::Error)
#undef QUADCOPTER_SIM_NAMED_LOG

bool NamedLog::allow(Throttle kind, double period) const
{
  const auto now = std::chrono::steady_clock::now();
  auto& last = last_[kind];
  if (last != std::chrono::steady_clock::time_point() &&
      now - last < std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(period)))
    return false;
  last = now;
  return true;
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
