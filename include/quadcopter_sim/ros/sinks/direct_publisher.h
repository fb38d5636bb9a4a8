// A ros::Publisher that publishes without roscpp's per-message topic lookup.
//
// Why: ros::Publisher::publish hands the topic's *name* to TopicManager::publish,
// which finds the topic's ros::Publication by a linear search over every topic the
// process advertises, under the topic table's lock, for every message. A swarm of N
// vehicles advertises about 3 N topics and publishes about 3 N messages a step, so
// that search grows as N squared: at 800 vehicles it was about 60 % of the process
// (docs/benchmarks.md, "Where the swarm's time goes"). DirectPublisher finds the
// publication once, at construction, and then does per message what roscpp 1.15's
// Publisher::publish(const boost::shared_ptr<M>&) + TopicManager::publish do after
// their lookup (ros_comm clients/roscpp/src/libros/publisher.cpp, topic_manager.cpp):
//   - no subscriber and not latched: only the publication's sequence number advances;
//   - no subscriber and latched: the sequence number advances and the message is kept
//     as it is; roscpp would serialise it and queue it for no one, but it is only
//     serialised (with that sequence number in its header) if a subscriber connects
//     while it is the last one (see "the latched message" below);
//   - otherwise it asks the publication which kinds of subscriber it has
//     (getPublishTypes): same-process subscribers of the same C++ type get the
//     message itself (no copy, as nodelets do), the rest get it serialised, and a
//     latched topic (with a subscriber) is always serialised; Publication::publish
//     then queues it, and a serialised message wakes roscpp's poll thread
//     (PollSet::signal);
//   - the latched message. roscpp 1.15 keeps a topic's latched message in the
//     Publisher's own private Impl (Publisher::publish stores it there, after the
//     publication's publish), not in the Publication: a subscriber that connects
//     later is handed it by the SubscriberCallbacks::push_latched_message_ hook of
//     that Publisher's callbacks. Publishing past ros::Publisher::publish leaves that
//     copy empty, so a late subscriber would get nothing (the cause of "no initial
//     odometry" in the first version of this). DirectPublisher therefore keeps the
//     latched message itself and adds its own callbacks with such a hook to the
//     publication (as NodeHandle::advertise does for a latched Publisher), removed
//     again before the Publisher goes (while they are there the publication is not
//     dropped by unadvertising).
// It falls back to ros::Publisher::publish (and forgets its latched message, so a late
// subscriber never gets two) whenever anything is off: no publication found, roscpp
// shutting down (ros::isShuttingDown(): TopicManager::publish's own shutdown check
// cannot be read from outside), or the publication dropped. The publication is held
// by a shared pointer, so it stays a valid object even if ros::shutdown() drops it
// between that check and the publish (roscpp's calls then do nothing: a dropped
// publication has no subscriber links and processes no queue); after shutdown it is
// not touched again (the destructor leaves the callbacks of a dropped publication).
//
// A sink that builds a message only for someone asks wanted() first (or calls
// publishLazily()): on a topic that is neither latched nor listened to, publish() would
// only advance the sequence number, which skip() does without the message (the swarm's
// /tf of every vehicle, 100 times a second, when nobody listens). A latched topic's
// message is always built: a late subscriber is owed the last one (docs/benchmarks.md,
// "Figures of 2026-12-24": the per-vehicle topics are latched, so this does not lower
// the swarm's cost of them).
//
// What it does not do: TopicManager::publish holds the topic table's lock during the
// publish, serialising every publish in the process; a DirectPublisher relies on the
// Publication's own locks instead (its subscriber links, publish queue and sequence
// number each have one). ros::Publication is roscpp's installed but internal class;
// this follows its 1.15 behaviour, and the swarm_lockstep and swarm_nodelet tests
// (late latched subscribers, inter- and intra-process) check it.
#pragma once

#include <cstring>
#include <functional>
#include <mutex>
#include <typeinfo>

#include <boost/shared_ptr.hpp>
#include <ros/forwards.h>
#include <ros/init.h>
#include <ros/poll_manager.h>
#include <ros/publication.h>
#include <ros/publisher.h>
#include <ros/serialization.h>

namespace quadcopter_sim
{
namespace ros_adapter
{
class DirectPublisher
{
 public:
  DirectPublisher() = default;
  /// Publishes what `publisher` would (an invalid publisher: nothing, as now).
  explicit DirectPublisher(const ros::Publisher& publisher);
  ~DirectPublisher();
  DirectPublisher(const DirectPublisher&) = delete;
  DirectPublisher& operator=(const DirectPublisher&) = delete;
  DirectPublisher(DirectPublisher&& other) noexcept;
  DirectPublisher& operator=(DirectPublisher&& other) noexcept;

  explicit operator bool() const { return static_cast<bool>(publisher_); }
  const ros::Publisher& publisher() const { return publisher_; }
  /// Whether messages skip ros::Publisher::publish (the publication was found).
  bool direct() const { return static_cast<bool>(publication_); }

  /// As ros::Publisher::publish(message): the message must not change afterwards.
  template <class M>
  void publish(const boost::shared_ptr<M>& message) const;

  /// False when a message would go nowhere: the publication was found, is neither
  /// latched nor dropped, roscpp is not shutting down, and nobody subscribes. publish()
  /// then only advances the publication's sequence number, which skip() does without a
  /// message: so a sink builds a message only when wanted(). A
  /// subscriber that connects between wanted() and skip() misses that one message,
  /// as it would have missed it by connecting just after a publish.
  bool wanted() const
  {
    return !publication_ || publication_->isLatching() || ros::isShuttingDown() || publication_->isDropped() ||
           publication_->hasSubscribers();
  }
  /// What publish() does with a message nobody is to get (only when !wanted()).
  void skip() const { publication_->incrementSequence(); }
  /// publish(make()) when wanted(), else skip(): `make` builds the message only when it
  /// goes somewhere.
  template <class Make>
  void publishLazily(const Make& make) const
  {
    if (wanted())
      publish(make());
    else
      skip();
  }

 private:
  /// The latched message, what Publisher::Impl::last_message_ is to roscpp.
  struct Latched
  {
    std::mutex mutex;
    ros::SerializedMessage message;
    /// A message published while nobody listened, serialised only when a subscriber connects.
    std::function<ros::SerializedMessage()> deferred;
    void push(const ros::SubscriberLinkPtr& link);
  };

  ros::Publisher publisher_;
  ros::PublicationPtr publication_;       ///< empty: publish through publisher_
  ros::SubscriberCallbacksPtr callbacks_;  ///< the latched-message hook (latched topics)
  boost::shared_ptr<Latched> latched_;     ///< shared with that hook

  void detach();
  void fallBack() const;
};

template <class M>
void DirectPublisher::publish(const boost::shared_ptr<M>& message) const
{
  if (!publication_ || ros::isShuttingDown() || publication_->isDropped())
  {
    fallBack();
    publisher_.publish(message);
    return;
  }
  // TopicManager::publish, after its lookup.
  ros::SerializedMessage m;
  const bool latching = publication_->isLatching();
  if (latched_)
  {
    // Nobody listens: what roscpp would do is serialise the message, queue it for no
    // one and keep it as the latched message. Keep the message instead and serialise
    // it only if a subscriber connects while it is the last one (Latched::push), with
    // the sequence number it would have had. Checked under the latched message's
    // lock, which the push hook takes too: a subscriber that connects now gets either
    // this message from the hook or it from the publication below.
    std::lock_guard<std::mutex> lock(latched_->mutex);
    if (!publication_->hasSubscribers())
    {
      const std::uint32_t seq = publication_->incrementSequence();
      latched_->message = ros::SerializedMessage();
      latched_->deferred = [message, seq]
      {
        ros::SerializedMessage bytes = ros::serialization::serializeMessage(*message);
        // Publication::enqueueMessage writes the sequence number into the header
        // (its first field, right after the length).
        if (ros::message_traits::hasHeader<M>())
          std::memcpy(bytes.message_start, &seq, sizeof seq);
        return bytes;
      };
      return;
    }
  }
  if (publication_->hasSubscribers() || latching)
  {
    bool serialize = false;
    bool nocopy = false;
    publication_->getPublishTypes(serialize, nocopy, typeid(M));
    if (nocopy)
    {
      m.type_info = &typeid(M);
      m.message = message;
    }
    if (serialize || latching)
    {
      const ros::SerializedMessage bytes = ros::serialization::serializeMessage(*message);
      m.buf = bytes.buf;
      m.num_bytes = bytes.num_bytes;
      m.message_start = bytes.message_start;
    }
    publication_->publish(m);  // hands the message to same-process subscribers, queues the bytes
    if (serialize)
      ros::PollManager::instance()->getPollSet().signal();
  }
  else
  {
    publication_->incrementSequence();
  }
  // Publisher::publish, after TopicManager::publish: the latched copy (bytes only).
  if (latched_)
  {
    std::lock_guard<std::mutex> lock(latched_->mutex);
    latched_->message = m;
    latched_->deferred = nullptr;
  }
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
