// DirectPublisher against ros::Publisher, in one process (so through roscpp's
// intra-process links, the nodelets' path): a late subscriber of a latched topic gets
// the last message once (also one kept unserialised while nobody listened, with its
// sequence number), a live subscriber of the same C++ type gets the message
// itself (no copy), and the topic goes when the publisher goes. The inter-process
// path (serialised, the poll thread woken) is checked by swarm_lockstep.test, whose
// test process subscribes late to the latched topics of a swarm and a single node.
#include <string>
#include <vector>

#include <boost/make_shared.hpp>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <ros/topic_manager.h>

#include "quadcopter_sim/ros/sinks/direct_publisher.h"
#include "ros_test_util.h"

using quadcopter_sim::ros_adapter::DirectPublisher;
using quadcopter_sim_test::spinFor;
using quadcopter_sim_test::waitFor;

namespace
{
constexpr double kTimeout = 10.0;  ///< wall seconds for a message to arrive
constexpr double kSettle = 0.3;    ///< wall seconds in which no further message may come

boost::shared_ptr<nav_msgs::Odometry> odometry(double x)
{
  auto m = boost::make_shared<nav_msgs::Odometry>();
  m->header.frame_id = "world";
  m->pose.pose.position.x = x;
  m->pose.pose.orientation.w = 1.0;
  return m;
}

bool advertised(const std::string& topic)
{
  std::vector<std::string> topics;
  ros::this_node::getAdvertisedTopics(topics);
  for (const auto& t : topics)
    if (t == topic)
      return true;
  return false;
}

struct Received
{
  std::vector<nav_msgs::Odometry::ConstPtr> messages;
  void add(const nav_msgs::Odometry::ConstPtr& m) { messages.push_back(m); }
};
}  // namespace

TEST(DirectPublisher, LateSubscriberOfALatchedTopicGetsTheLastMessageOnce)
{
  ros::NodeHandle nh("~");
  DirectPublisher pub(nh.advertise<nav_msgs::Odometry>("latched", 10, true));
  ASSERT_TRUE(pub.direct());
  pub.publish(odometry(1.0));
  pub.publish(odometry(2.0));
  spinFor(kSettle);  // nobody listens yet

  Received got;
  ros::Subscriber sub = nh.subscribe("latched", 10, &Received::add, &got);
  ASSERT_TRUE(waitFor([&] { return !got.messages.empty(); }, kTimeout)) << "no latched message";
  spinFor(kSettle);
  ASSERT_EQ(got.messages.size(), 1u);
  EXPECT_EQ(got.messages[0]->pose.pose.position.x, 2.0);
  EXPECT_EQ(got.messages[0]->header.frame_id, "world");
}

TEST(DirectPublisher, LateSubscriberGetsWhatRosPublisherWouldGive)
{
  ros::NodeHandle nh("~");
  ros::Publisher plain = nh.advertise<nav_msgs::Odometry>("plain", 10, true);
  DirectPublisher direct(nh.advertise<nav_msgs::Odometry>("direct", 10, true));
  for (double x : { 3.0, 4.0, 5.0 })
  {
    plain.publish(odometry(x));
    direct.publish(odometry(x));
  }
  spinFor(kSettle);
  Received from_plain, from_direct;
  ros::Subscriber a = nh.subscribe("plain", 10, &Received::add, &from_plain);
  ros::Subscriber b = nh.subscribe("direct", 10, &Received::add, &from_direct);
  ASSERT_TRUE(waitFor([&] { return !from_plain.messages.empty() && !from_direct.messages.empty(); }, kTimeout));
  spinFor(kSettle);
  ASSERT_EQ(from_direct.messages.size(), from_plain.messages.size());
  EXPECT_EQ(from_direct.messages.back()->pose.pose.position.x, from_plain.messages.back()->pose.pose.position.x);
}

TEST(DirectPublisher, LatchedMessagePublishedToNobodyArrivesAsRosPublisherSendsIt)
{
  // While nobody listens, DirectPublisher keeps a latched topic's message unserialised
  // and serialises it only when a subscriber connects: the subscriber must get the
  // same message, with the same header sequence number, as from ros::Publisher; and
  // the numbering goes on from there.
  ros::NodeHandle nh("~");
  ros::Publisher plain = nh.advertise<nav_msgs::Odometry>("plain_seq", 10, true);
  DirectPublisher direct(nh.advertise<nav_msgs::Odometry>("direct_seq", 10, true));
  ASSERT_TRUE(direct.direct());
  for (double x : { 6.0, 7.0, 8.0 })
  {
    plain.publish(odometry(x));
    direct.publish(odometry(x));
  }
  spinFor(kSettle);  // roscpp's poll thread numbers the plain publisher's queued messages
  Received from_plain, from_direct;
  ros::Subscriber a = nh.subscribe("plain_seq", 10, &Received::add, &from_plain);
  ros::Subscriber b = nh.subscribe("direct_seq", 10, &Received::add, &from_direct);
  ASSERT_TRUE(waitFor([&] { return !from_plain.messages.empty() && !from_direct.messages.empty(); }, kTimeout));
  spinFor(kSettle);
  ASSERT_EQ(from_plain.messages.size(), 1u);
  ASSERT_EQ(from_direct.messages.size(), 1u);
  EXPECT_EQ(from_direct.messages[0]->pose.pose.position.x, 8.0);
  EXPECT_EQ(from_direct.messages[0]->header.frame_id, "world");
  EXPECT_EQ(from_direct.messages[0]->header.seq, from_plain.messages[0]->header.seq);
  EXPECT_EQ(from_direct.messages[0]->header.seq, 2u);  // the third message: 0, 1, 2

  // With a subscriber, the next message goes out at once; a later subscriber gets it.
  plain.publish(odometry(9.0));
  direct.publish(odometry(9.0));
  ASSERT_TRUE(waitFor([&] { return from_plain.messages.size() == 2 && from_direct.messages.size() == 2; }, kTimeout));
  EXPECT_EQ(from_direct.messages[1]->pose.pose.position.x, 9.0);
  Received late;
  ros::Subscriber c = nh.subscribe("direct_seq", 10, &Received::add, &late);
  ASSERT_TRUE(waitFor([&] { return !late.messages.empty(); }, kTimeout));
  spinFor(kSettle);
  ASSERT_EQ(late.messages.size(), 1u);
  EXPECT_EQ(late.messages[0]->pose.pose.position.x, 9.0);
}

TEST(DirectPublisher, LiveSubscriberInTheProcessGetsTheMessageItself)
{
  ros::NodeHandle nh("~");
  DirectPublisher pub(nh.advertise<nav_msgs::Odometry>("live", 10, false));
  ASSERT_TRUE(pub.direct());
  Received got;
  ros::Subscriber sub = nh.subscribe("live", 10, &Received::add, &got);
  ASSERT_TRUE(waitFor([&] { return pub.publisher().getNumSubscribers() > 0; }, kTimeout));
  const auto sent = odometry(6.0);
  pub.publish(sent);
  ASSERT_TRUE(waitFor([&] { return !got.messages.empty(); }, kTimeout));
  spinFor(kSettle);
  ASSERT_EQ(got.messages.size(), 1u);
  EXPECT_EQ(got.messages[0].get(), sent.get()) << "copied, not handed over";
}

TEST(DirectPublisher, LazyPublishBuildsOnlyWhatSomeoneGetsAndKeepsTheSequence)
{
  // Not latched, nobody listening: publishLazily() builds no message, and the sequence
  // number advances as ros::Publisher's does for a message published to nobody; a
  // latched topic and a topic with a subscriber are always built and sent.
  ros::NodeHandle nh("~");
  ros::Publisher plain = nh.advertise<nav_msgs::Odometry>("lazy_plain", 10, false);
  DirectPublisher direct(nh.advertise<nav_msgs::Odometry>("lazy_direct", 10, false));
  DirectPublisher latched(nh.advertise<nav_msgs::Odometry>("lazy_latched", 10, true));
  ASSERT_TRUE(direct.direct());
  int built = 0;
  const auto make = [&built](double x)
  {
    ++built;
    return odometry(x);
  };
  for (double x : { 1.0, 2.0, 3.0 })
  {
    plain.publish(odometry(x));
    direct.publishLazily([&] { return make(x); });
  }
  EXPECT_FALSE(direct.wanted());
  EXPECT_EQ(built, 0) << "a message was built for nobody";
  // The publications' sequence numbers (roscpp writes them into the header of what it
  // serialises): advanced by the three messages to nobody, as ros::Publisher's.
  const auto sequence = [&nh](const std::string& topic)
  { return ros::TopicManager::instance()->lookupPublication(nh.resolveName(topic))->getSequence(); };
  EXPECT_EQ(sequence("lazy_direct"), sequence("lazy_plain"));
  EXPECT_EQ(sequence("lazy_direct"), 3u);
  latched.publishLazily([&] { return make(9.0); });
  EXPECT_TRUE(latched.wanted());
  EXPECT_EQ(built, 1) << "a latched topic's message must be kept for a late subscriber";

  Received from_plain, from_direct;
  ros::Subscriber a = nh.subscribe("lazy_plain", 10, &Received::add, &from_plain);
  ros::Subscriber b = nh.subscribe("lazy_direct", 10, &Received::add, &from_direct);
  ASSERT_TRUE(waitFor([&] { return plain.getNumSubscribers() > 0 && direct.publisher().getNumSubscribers() > 0; },
                      kTimeout));
  EXPECT_TRUE(direct.wanted());
  plain.publish(odometry(4.0));
  direct.publishLazily([&] { return make(4.0); });
  EXPECT_EQ(built, 2);
  ASSERT_TRUE(waitFor([&] { return !from_plain.messages.empty() && !from_direct.messages.empty(); }, kTimeout));
  spinFor(kSettle);
  ASSERT_EQ(from_direct.messages.size(), 1u);
  EXPECT_EQ(from_direct.messages[0]->pose.pose.position.x, 4.0);
  EXPECT_EQ(sequence("lazy_direct"), sequence("lazy_plain"));
}

TEST(DirectPublisher, TopicGoesWithThePublisher)
{
  ros::NodeHandle nh("~");
  const std::string topic = nh.resolveName("going");
  {
    DirectPublisher pub(nh.advertise<nav_msgs::Odometry>("going", 10, true));
    pub.publish(odometry(7.0));
    EXPECT_TRUE(advertised(topic));
    DirectPublisher moved(std::move(pub));
    EXPECT_TRUE(moved.direct());
    EXPECT_FALSE(pub.direct());  // NOLINT(bugprone-use-after-move): moved-from state
  }
  EXPECT_FALSE(advertised(topic)) << "the publication outlived its publisher";
}

TEST(DirectPublisher, InvalidPublisherPublishesNothing)
{
  DirectPublisher none;
  EXPECT_FALSE(none);
  EXPECT_FALSE(none.direct());
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_direct_publisher");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
