#include "quadcopter_sim/ros/sinks/direct_publisher.h"

#include <utility>

#include <boost/make_shared.hpp>
#include <ros/init.h>
#include <ros/subscriber_link.h>
#include <ros/topic_manager.h>

namespace quadcopter_sim
{
namespace ros_adapter
{
void DirectPublisher::Latched::push(const ros::SubscriberLinkPtr& link)
{
  // As Publisher::Impl::pushLastMessage.
  std::lock_guard<std::mutex> lock(mutex);
  if (deferred)
  {
    message = deferred();
    deferred = nullptr;
  }
  if (message.buf)
    link->enqueueMessage(message, true, true);
}

DirectPublisher::DirectPublisher(const ros::Publisher& publisher) : publisher_(publisher)
{
  if (!publisher_ || ros::isShuttingDown())
    return;
  const ros::PublicationPtr publication = ros::TopicManager::instance()->lookupPublication(publisher_.getTopic());
  if (!publication || publication->isDropped())
    return;
  if (publisher_.isLatched())
  {
    latched_ = boost::make_shared<Latched>();
    callbacks_ = boost::make_shared<ros::SubscriberCallbacks>();
    const boost::shared_ptr<Latched> latched = latched_;
    callbacks_->push_latched_message_ = [latched](const ros::SubscriberLinkPtr& link) { latched->push(link); };
    publication->addCallbacks(callbacks_);
  }
  publication_ = publication;
}

DirectPublisher::~DirectPublisher()
{
  detach();
}

DirectPublisher::DirectPublisher(DirectPublisher&& other) noexcept
  : publisher_(other.publisher_),
    publication_(std::move(other.publication_)),
    callbacks_(std::move(other.callbacks_)),
    latched_(std::move(other.latched_))
{
  other.publication_.reset();
  other.callbacks_.reset();
  other.latched_.reset();
}

DirectPublisher& DirectPublisher::operator=(DirectPublisher&& other) noexcept
{
  if (this != &other)
  {
    detach();
    publisher_ = other.publisher_;
    publication_ = std::move(other.publication_);
    callbacks_ = std::move(other.callbacks_);
    latched_ = std::move(other.latched_);
    other.publication_.reset();
    other.callbacks_.reset();
    other.latched_.reset();
  }
  return *this;
}

void DirectPublisher::detach()
{
  // Before publisher_ goes: while these callbacks are on the publication, unadvertising
  // the Publisher would not drop it (TopicManager::unadvertise drops a publication
  // when its last callbacks go). A publication that shutdown dropped is left alone.
  if (publication_ && callbacks_ && !ros::isShuttingDown() && !publication_->isDropped())
    publication_->removeCallbacks(callbacks_);
  callbacks_.reset();
  publication_.reset();
  latched_.reset();
}

void DirectPublisher::fallBack() const
{
  // From here on Publisher::publish keeps the latched message: forget ours, so that a
  // late subscriber does not get an older one as well.
  if (latched_)
  {
    std::lock_guard<std::mutex> lock(latched_->mutex);
    latched_->message = ros::SerializedMessage();
    latched_->deferred = nullptr;
  }
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
