// BagWriter against rosbag::Bag: the same write calls must give the same file, and
// rosbag's reader must see the same messages, connections, times and index.
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/String.h>
#include <std_msgs/UInt8MultiArray.h>
#include <tf2_msgs/TFMessage.h>

#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/ros/sinks/bag_writer.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
/// The bags of this test program: named after its process (tests may run
/// concurrently), removed when it exits.
struct ScratchFiles
{
  std::vector<std::string> paths;
  ~ScratchFiles()
  {
    for (const std::string& path : paths)
      std::remove(path.c_str());
  }
};

std::string tempPath(const std::string& name)
{
  static ScratchFiles files;
  const std::string path = testing::TempDir() + "bag_writer_test_" + std::to_string(getpid()) + "_" + name;
  files.paths.push_back(path);
  return path;
}

std::vector<char> fileBytes(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// The fields of the bag header record (the first record after the version line).
std::map<std::string, std::string> bagHeaderFields(const std::string& path)
{
  const std::vector<char> bytes = fileBytes(path);
  std::map<std::string, std::string> fields;
  if (bytes.size() < 13 + 8)
    return fields;
  std::uint32_t length;
  std::memcpy(&length, &bytes[13], 4);
  std::size_t at = 17;
  while (at < 17 + length && at + 4 <= bytes.size())
  {
    std::uint32_t field;
    std::memcpy(&field, &bytes[at], 4);
    const std::string text(&bytes[at + 4], field);
    fields[text.substr(0, text.find('='))] = text.substr(text.find('=') + 1);
    at += 4 + field;
  }
  return fields;
}

std::uint32_t headerU32(const std::map<std::string, std::string>& fields, const std::string& name)
{
  std::uint32_t value = 0;
  const auto it = fields.find(name);
  if (it != fields.end() && it->second.size() == 4)
    std::memcpy(&value, it->second.data(), 4);
  return value;
}

/// A record of the file: its header fields and where its data are.
struct Record
{
  std::map<std::string, std::string> fields;
  std::size_t position = 0, data = 0;
  std::uint32_t data_length = 0;

  std::uint8_t op() const
  {
    const auto it = fields.find("op");
    return it == fields.end() || it->second.size() != 1 ? 0 : static_cast<std::uint8_t>(it->second[0]);
  }
  std::uint32_t u32(const std::string& name) const { return headerU32(fields, name); }
  std::uint64_t u64(const std::string& name) const
  {
    std::uint64_t value = 0;
    const auto it = fields.find(name);
    if (it != fields.end() && it->second.size() == 8)
      std::memcpy(&value, it->second.data(), 8);
    return value;
  }
  ros::Time time(const std::string& name) const
  {
    const std::uint64_t value = u64(name);
    return ros::Time(static_cast<std::uint32_t>(value), static_cast<std::uint32_t>(value >> 32));
  }
};

std::uint32_t u32At(const std::vector<char>& bytes, std::size_t at)
{
  std::uint32_t value;
  std::memcpy(&value, &bytes[at], 4);
  return value;
}

/// Reads the record at `at` of bytes[0, end); false if it does not fit.
bool readRecord(const std::vector<char>& bytes, std::size_t at, std::size_t end, Record* record)
{
  record->fields.clear();
  record->position = at;
  if (at + 4 > end)
    return false;
  const std::uint32_t header_length = u32At(bytes, at);
  std::size_t p = at + 4;
  const std::size_t header_end = p + header_length;
  if (header_end + 4 > end)
    return false;
  while (p < header_end)
  {
    if (p + 4 > header_end)
      return false;
    const std::uint32_t length = u32At(bytes, p);
    if (p + 4 + length > header_end)
      return false;
    const std::string text(&bytes[p + 4], length);
    const auto equals = text.find('=');
    if (equals == std::string::npos)
      return false;
    record->fields[text.substr(0, equals)] = text.substr(equals + 1);
    p += 4 + length;
  }
  record->data_length = u32At(bytes, header_end);
  record->data = header_end + 4;
  return record->data + record->data_length <= end;
}

/// Checks the file's structure against the bag format 2.0 on its own (without
/// rosbag): every chunk and its index records, the chunk infos (positions, time
/// ranges, counts), the connection records, the bag header. Returns the number of
/// messages.
std::size_t verifyStructure(const std::string& path)
{
  const std::vector<char> bytes = fileBytes(path);
  EXPECT_GE(bytes.size(), 13u + 4104u);
  if (bytes.size() < 13 + 4104)
    return 0;
  EXPECT_EQ(std::string(bytes.data(), 13), "#ROSBAG V2.0\n");
  Record header;
  EXPECT_TRUE(readRecord(bytes, 13, bytes.size(), &header));
  EXPECT_EQ(header.op(), 0x03);
  EXPECT_EQ(header.data - 8 - 13 + header.data_length, 4096u) << "the bag header record is 4096 bytes";
  const std::uint64_t index_pos = header.u64("index_pos");
  EXPECT_GE(index_pos, 13u + 4104u);
  EXPECT_LE(index_pos, bytes.size());
  if (index_pos < 13 + 4104 || index_pos > bytes.size())
    return 0;

  struct Chunk
  {
    std::size_t position;
    ros::Time start, end;
    std::map<std::uint32_t, std::uint32_t> counts;
  };
  std::vector<Chunk> chunks;
  std::map<std::uint32_t, std::string> connections;  // id -> the whole record, as written in a chunk
  std::size_t messages = 0;
  std::size_t at = 13 + 4104;
  Record record;
  while (at < index_pos)
  {
    EXPECT_TRUE(readRecord(bytes, at, index_pos, &record)) << at;
    EXPECT_EQ(record.op(), 0x05) << "a chunk at " << at;
    if (record.op() != 0x05)
      return messages;
    EXPECT_EQ(record.fields["compression"], "none");
    EXPECT_EQ(record.u32("size"), record.data_length);
    Chunk chunk { at, ros::TIME_MAX, ros::TIME_MIN, {} };
    std::map<std::uint32_t, std::vector<std::pair<ros::Time, std::uint32_t>>> index;
    const std::size_t chunk_end = record.data + record.data_length;
    Record inner;
    for (std::size_t p = record.data; p < chunk_end; p = inner.data + inner.data_length)
    {
      EXPECT_TRUE(readRecord(bytes, p, chunk_end, &inner)) << p;
      if (inner.op() == 0x07)
      {
        const std::uint32_t id = inner.u32("conn");
        EXPECT_EQ(connections.count(id), 0u) << "connection " << id << " written twice in chunks";
        EXPECT_EQ(id, connections.size()) << "connection ids in the order of first use";
        connections[id] = std::string(&bytes[p], inner.data + inner.data_length - p);
        continue;
      }
      EXPECT_EQ(inner.op(), 0x02) << p;
      const std::uint32_t id = inner.u32("conn");
      EXPECT_EQ(connections.count(id), 1u) << "a message before its connection record";
      const ros::Time time = inner.time("time");
      index[id].emplace_back(time, static_cast<std::uint32_t>(p - record.data));
      chunk.start = std::min(chunk.start, time);
      chunk.end = std::max(chunk.end, time);
      ++chunk.counts[id];
      ++messages;
    }
    EXPECT_FALSE(index.empty()) << "an empty chunk";
    at = chunk_end;
    // One index data record per connection of the chunk, by id, entries by time.
    for (auto& connection : index)
    {
      EXPECT_TRUE(readRecord(bytes, at, index_pos, &record));
      EXPECT_EQ(record.op(), 0x04);
      EXPECT_EQ(record.u32("ver"), 1u);
      EXPECT_EQ(record.u32("conn"), connection.first);
      auto& entries = connection.second;
      std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      EXPECT_EQ(record.u32("count"), entries.size());
      EXPECT_EQ(record.data_length, 12 * entries.size());
      for (std::size_t i = 0; i < entries.size() && 12 * i + 12 <= record.data_length; ++i)
      {
        const std::size_t e = record.data + 12 * i;
        EXPECT_EQ(ros::Time(u32At(bytes, e), u32At(bytes, e + 4)), entries[i].first);
        EXPECT_EQ(u32At(bytes, e + 8), entries[i].second);
      }
      at = record.data + record.data_length;
    }
    chunks.push_back(chunk);
  }
  EXPECT_EQ(at, index_pos);
  // The index: the connection records by id (the same as in the chunks), the chunk infos.
  EXPECT_EQ(header.u32("conn_count"), connections.size());
  EXPECT_EQ(header.u32("chunk_count"), chunks.size());
  for (const auto& connection : connections)
  {
    EXPECT_TRUE(readRecord(bytes, at, bytes.size(), &record));
    EXPECT_EQ(record.op(), 0x07);
    EXPECT_EQ(std::string(&bytes[at], record.data + record.data_length - at), connection.second);
    EXPECT_NE(record.fields["topic"], "");
    at = record.data + record.data_length;
  }
  for (const Chunk& chunk : chunks)
  {
    EXPECT_TRUE(readRecord(bytes, at, bytes.size(), &record));
    EXPECT_EQ(record.op(), 0x06);
    EXPECT_EQ(record.u32("ver"), 1u);
    EXPECT_EQ(record.u64("chunk_pos"), chunk.position);
    EXPECT_EQ(record.time("start_time"), chunk.start);
    EXPECT_EQ(record.time("end_time"), chunk.end);
    EXPECT_EQ(record.u32("count"), chunk.counts.size());
    EXPECT_EQ(record.data_length, 8 * chunk.counts.size());
    std::size_t e = record.data;
    for (const auto& count : chunk.counts)
    {
      if (e + 8 > record.data + record.data_length)
        break;
      EXPECT_EQ(u32At(bytes, e), count.first);
      EXPECT_EQ(u32At(bytes, e + 4), count.second);
      e += 8;
    }
    at = record.data + record.data_length;
  }
  EXPECT_EQ(at, bytes.size()) << "nothing after the chunk infos";
  return messages;
}

/// One message as rosbag's reader returns it.
struct Read
{
  std::string topic, datatype, md5sum, definition;
  std::map<std::string, std::string> connection_header;
  ros::Time time;
  std::vector<std::uint8_t> bytes;

  bool operator==(const Read& o) const
  {
    return topic == o.topic && datatype == o.datatype && md5sum == o.md5sum && definition == o.definition &&
           connection_header == o.connection_header && time == o.time && bytes == o.bytes;
  }
};

std::vector<Read> readView(rosbag::View& view)
{
  std::vector<Read> out;
  for (const rosbag::MessageInstance& m : view)
  {
    Read r;
    r.topic = m.getTopic();
    r.datatype = m.getDataType();
    r.md5sum = m.getMD5Sum();
    r.definition = m.getMessageDefinition();
    r.connection_header = *m.getConnectionHeader();
    r.time = m.getTime();
    r.bytes.resize(m.size());
    ros::serialization::OStream stream(r.bytes.data(), static_cast<std::uint32_t>(r.bytes.size()));
    m.write(stream);
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<Read> readAll(const std::string& path)
{
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  return readView(view);
}

/// Expects the two bags to read the same, message by message, and to be the same
/// file.
void expectSameBags(const std::string& ours, const std::string& theirs, std::size_t expected_messages)
{
  const std::vector<Read> a = readAll(ours), b = readAll(theirs);
  ASSERT_EQ(a.size(), expected_messages);
  ASSERT_EQ(b.size(), expected_messages);
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    ASSERT_EQ(a[i].topic, b[i].topic) << i;
    ASSERT_EQ(a[i].datatype, b[i].datatype) << i;
    ASSERT_EQ(a[i].md5sum, b[i].md5sum) << i;
    ASSERT_EQ(a[i].definition, b[i].definition) << i;
    ASSERT_EQ(a[i].connection_header, b[i].connection_header) << i;
    ASSERT_EQ(a[i].time, b[i].time) << i;
    ASSERT_EQ(a[i].bytes, b[i].bytes) << i << " " << a[i].topic;
  }
  // Per topic too (the connection index).
  rosbag::Bag bag_a(ours, rosbag::bagmode::Read), bag_b(theirs, rosbag::bagmode::Read);
  rosbag::View all(bag_a);
  for (const rosbag::ConnectionInfo* c : all.getConnections())
  {
    rosbag::View va(bag_a, rosbag::TopicQuery(c->topic)), vb(bag_b, rosbag::TopicQuery(c->topic));
    EXPECT_EQ(va.size(), vb.size()) << c->topic;
    const std::vector<Read> ra = readView(va), rb = readView(vb);
    EXPECT_TRUE(ra == rb) << c->topic;
  }
  // The same bytes: the same records in the same order.
  const std::vector<char> bytes_a = fileBytes(ours), bytes_b = fileBytes(theirs);
  EXPECT_EQ(bytes_a.size(), bytes_b.size());
  EXPECT_TRUE(bytes_a == bytes_b) << "the files differ";
  EXPECT_EQ(bagHeaderFields(ours), bagHeaderFields(theirs));
  EXPECT_EQ(verifyStructure(ours), expected_messages);
}

/// A scripted mix of messages: the offline tool's types, strings of all lengths,
/// a message larger than a chunk, record times that go back and repeat.
struct Sample
{
  struct Entry
  {
    int kind;
    std::string topic;
    ros::Time time;
  };
  std::vector<Entry> entries;
  std::vector<nav_msgs::Odometry> odom;
  std::vector<sensor_msgs::Imu> imu;
  std::vector<tf2_msgs::TFMessage> tf;
  std::vector<RotorSpeeds> rotor_speeds;
  std::vector<std_msgs::String> text;
  std::vector<std_msgs::UInt8MultiArray> blob;

  explicit Sample(int n)
  {
    std::uint32_t seed = 12345;
    auto next = [&seed] { return seed = seed * 1664525u + 1013904223u; };
    auto real = [&next] { return static_cast<double>(next() % 200001) / 1000.0 - 100.0; };
    for (int i = 0; i < n; ++i)
    {
      // Mostly increasing times; every 37th goes back 50 ms, every 11th repeats.
      ros::Time time = ros::Time(100, 0) + ros::Duration(0, 1000000) * i;
      if (i % 37 == 36)
        time -= ros::Duration(0, 50000000);
      if (i % 11 == 10 && !entries.empty())
        time = entries.back().time;
      const int kind = i % 500 == 5 ? 5 : static_cast<int>(next() % 6);
      switch (kind)
      {
        case 0:
        {
          nav_msgs::Odometry m;
          m.header.stamp = time;
          m.header.seq = i;
          m.header.frame_id = "world";
          m.child_frame_id = "base_link";
          m.pose.pose.position.x = real();
          m.twist.twist.angular.z = real();
          m.pose.covariance[7] = real();
          odom.push_back(m);
          entries.push_back({ kind, i % 3 ? "/quadcopter/odom" : "/quadcopter/odometry_sensor/odom", time });
          break;
        }
        case 1:
        {
          sensor_msgs::Imu m;
          m.header.stamp = time;
          m.header.frame_id = "base_link";
          m.linear_acceleration.z = real();
          m.orientation.w = 1.0;
          imu.push_back(m);
          entries.push_back({ kind, "/quadcopter/imu", time });
          break;
        }
        case 2:
        {
          tf2_msgs::TFMessage m;
          m.transforms.resize(1 + next() % 3);
          m.transforms[0].header.stamp = time;
          m.transforms[0].child_frame_id = "base_link";
          m.transforms[0].transform.translation.y = real();
          tf.push_back(m);
          entries.push_back({ kind, "/tf", time });
          break;
        }
        case 3:
        {
          RotorSpeeds m;
          m.header.stamp = time;
          for (double& w : m.angular_velocities)
            w = real();
          rotor_speeds.push_back(m);
          entries.push_back({ kind, "/quadcopter/rotor_speeds", time });
          break;
        }
        case 4:
        {
          std_msgs::String m;
          m.data.assign(next() % 3000, static_cast<char>('a' + i % 26));
          text.push_back(m);
          entries.push_back({ kind, "/text", time });
          break;
        }
        default:
        {
          std_msgs::UInt8MultiArray m;
          // Now and then one larger than the default chunk threshold.
          m.data.resize(i % 500 == 5 ? 900 * 1024 : next() % 64);
          for (std::size_t k = 0; k < m.data.size(); ++k)
            m.data[k] = static_cast<std::uint8_t>(k * 7 + i);
          blob.push_back(m);
          entries.push_back({ kind, "/blob", time });
          break;
        }
      }
    }
  }

  template <class Bag>
  void writeTo(Bag& bag) const
  {
    std::size_t at[6] = {};
    for (const Entry& e : entries)
    {
      switch (e.kind)
      {
        case 0:
          bag.write(e.topic, e.time, odom[at[0]++]);
          break;
        case 1:
          bag.write(e.topic, e.time, imu[at[1]++]);
          break;
        case 2:
          bag.write(e.topic, e.time, tf[at[2]++]);
          break;
        case 3:
          bag.write(e.topic, e.time, rotor_speeds[at[3]++]);
          break;
        case 4:
          bag.write(e.topic, e.time, text[at[4]++]);
          break;
        default:
          bag.write(e.topic, e.time, blob[at[5]++]);
          break;
      }
    }
  }
};

/// Writes `sample` with both writers at `threshold`; returns the two paths.
std::pair<std::string, std::string> writeBoth(const Sample& sample, const std::string& name, std::uint32_t threshold)
{
  const std::string ours = tempPath(name + "_bag_writer.bag"), theirs = tempPath(name + "_rosbag.bag");
  {
    BagWriter bag;
    bag.setChunkThreshold(threshold);
    bag.open(ours);
    sample.writeTo(bag);
    bag.close();
  }
  {
    rosbag::Bag bag;
    bag.setChunkThreshold(threshold);
    bag.open(theirs, rosbag::bagmode::Write);
    sample.writeTo(bag);
    bag.close();
  }
  return { ours, theirs };
}

TEST(BagWriter, WritesWhatRosbagWrites)
{
  const Sample sample(3000);
  const auto paths = writeBoth(sample, "same", BagWriter::kDefaultChunkThreshold);
  expectSameBags(paths.first, paths.second, sample.entries.size());
  const auto header = bagHeaderFields(paths.first);
  EXPECT_EQ(headerU32(header, "conn_count"), 7u);
  EXPECT_GT(headerU32(header, "chunk_count"), 2u);  // the large messages end chunks
}

TEST(BagWriter, ManySmallChunks)
{
  const Sample sample(1500);
  for (const std::uint32_t threshold : { 0u, 1u, 500u, 4096u, 100000u })
  {
    const auto paths = writeBoth(sample, "chunks" + std::to_string(threshold), threshold);
    expectSameBags(paths.first, paths.second, sample.entries.size());
    const std::uint32_t chunks = headerU32(bagHeaderFields(paths.first), "chunk_count");
    if (threshold <= 1)
    {
      EXPECT_EQ(chunks, sample.entries.size()) << "a chunk per message";
    }
    else
    {
      EXPECT_GT(chunks, 3u) << threshold;
    }
  }
}

TEST(BagWriter, EmptyBag)
{
  const std::string ours = tempPath("empty_bag_writer.bag"), theirs = tempPath("empty_rosbag.bag");
  {
    // A connection without messages is not in the file; the destructor closes the bag.
    BagWriter bag(ours);
    bag.connection<nav_msgs::Odometry>("/never_written");
  }
  {
    rosbag::Bag bag(theirs, rosbag::bagmode::Write);
  }
  expectSameBags(ours, theirs, 0);
  rosbag::Bag bag(ours, rosbag::bagmode::Read);
  rosbag::View view(bag);
  EXPECT_EQ(view.size(), 0u);
  EXPECT_TRUE(view.getConnections().empty());
  EXPECT_EQ(fileBytes(ours).size(), 13u + 4104u);
}

TEST(BagWriter, TimeRangeQueriesUseTheIndex)
{
  const Sample sample(2000);
  const auto paths = writeBoth(sample, "ranges", 8192);
  rosbag::Bag ours(paths.first, rosbag::bagmode::Read), theirs(paths.second, rosbag::bagmode::Read);
  const ros::Time start(100, 0);
  const std::pair<double, double> ranges[] = { { 0.0, 0.0 },   { 0.0, 0.5 },    { 0.25, 0.2501 }, { 0.5, 1.2 },
                                               { 1.0, 1.0 },   { 1.9, 5.0 },    { -1.0, 0.0 },    { 3.0, 4.0 },
                                               { 0.123, 0.9 }, { 0.049, 0.051 } };
  for (const auto& range : ranges)
  {
    const ros::Time t0 = start + ros::Duration(std::max(range.first, -99.0)), t1 = start + ros::Duration(range.second);
    std::size_t expected = 0;
    std::map<std::string, std::size_t> expected_by_topic;
    for (const Sample::Entry& e : sample.entries)
      if (e.time >= t0 && e.time <= t1)
      {
        ++expected;
        ++expected_by_topic[e.topic];
      }
    rosbag::View va(ours, t0, t1), vb(theirs, t0, t1);
    EXPECT_EQ(va.size(), expected) << t0 << " " << t1;
    const std::vector<Read> ra = readView(va), rb = readView(vb);
    ASSERT_EQ(ra.size(), expected) << t0 << " " << t1;
    EXPECT_TRUE(ra == rb);
    for (const Read& r : ra)
    {
      EXPECT_GE(r.time, t0);
      EXPECT_LE(r.time, t1);
    }
    for (const auto& topic : { "/quadcopter/odom", "/quadcopter/imu", "/tf", "/text", "/blob" })
    {
      rosbag::View vt(ours, rosbag::TopicQuery(topic), t0, t1);
      EXPECT_EQ(vt.size(), expected_by_topic[topic]) << topic << " " << t0 << " " << t1;
      std::size_t n = 0;
      for (const rosbag::MessageInstance& m : vt)
      {
        EXPECT_EQ(m.getTopic(), topic);
        ++n;
      }
      EXPECT_EQ(n, expected_by_topic[topic]);
    }
  }
  // The whole bag's time range, as the index has it.
  rosbag::View all(ours);
  ros::Time first = sample.entries.front().time, last = first;
  for (const Sample::Entry& e : sample.entries)
  {
    first = std::min(first, e.time);
    last = std::max(last, e.time);
  }
  EXPECT_EQ(all.getBeginTime(), first);
  EXPECT_EQ(all.getEndTime(), last);
}

TEST(BagWriter, ReopeningStartsANewFile)
{
  const Sample sample(400);
  BagWriter bag;
  bag.setChunkThreshold(2000);
  const std::string first = tempPath("reopen1.bag"), second = tempPath("reopen2.bag");
  bag.open(first);
  std_msgs::String text;
  text.data = "first file";
  bag.write("/only_in_the_first", ros::Time(5, 0), text);
  bag.open(second);  // closes the first
  sample.writeTo(bag);
  bag.close();
  bag.close();  // a second close does nothing
  ASSERT_EQ(readAll(first).size(), 1u);
  const std::string theirs = tempPath("reopen_rosbag.bag");
  {
    rosbag::Bag reference(theirs, rosbag::bagmode::Write);
    reference.setChunkThreshold(2000);
    sample.writeTo(reference);
  }
  expectSameBags(second, theirs, sample.entries.size());
}

TEST(BagWriter, TypedConnectionsWriteTheSameAsTopics)
{
  const std::string by_connection = tempPath("typed.bag"), by_topic = tempPath("untyped.bag");
  RotorSpeeds m;
  {
    BagWriter bag(by_connection);
    const BagConnection<RotorSpeeds> c = bag.connection<RotorSpeeds>("/rs");
    EXPECT_EQ(bag.connection<RotorSpeeds>("/rs").index(), c.index());
    for (int i = 0; i < 100; ++i)
    {
      m.angular_velocities[0] = i;
      bag.write(c, ros::Time(1, i), m);
    }
    bag.close();
  }
  {
    rosbag::Bag bag(by_topic, rosbag::bagmode::Write);
    for (int i = 0; i < 100; ++i)
    {
      m.angular_velocities[0] = i;
      bag.write("/rs", ros::Time(1, i), m);
    }
  }
  expectSameBags(by_connection, by_topic, 100);
}

TEST(BagWriter, ErrorsAreThoseOfRosbag)
{
  std_msgs::String text;
  {
    BagWriter never_opened;
    EXPECT_THROW(never_opened.write("/t", ros::Time(1, 0), text), rosbag::BagIOException);
    EXPECT_NO_THROW(never_opened.close());
  }
  EXPECT_THROW(BagWriter("/nonexistent-directory/x.bag"), rosbag::BagIOException);
  try
  {
    BagWriter bag("/nonexistent-directory/x.bag");
    FAIL();
  }
  catch (const rosbag::BagIOException& e)
  {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-directory/x.bag"), std::string::npos) << e.what();
  }

  const std::string path = tempPath("errors.bag");
  BagWriter bag(path);
  EXPECT_THROW(bag.write("/t", ros::Time(0, 0), text), rosbag::BagException);  // before TIME_MIN
  EXPECT_THROW(bag.write("/t", ros::Time(), text), rosbag::BagException);
  bag.write("/t", ros::TIME_MIN, text);
  EXPECT_THROW(bag.write("/t", ros::Time(1, 0), RotorSpeeds()), rosbag::BagException);  // another type
  bag.write("/t", ros::Time(2, 0), text);
  bag.close();
  const std::vector<Read> read = readAll(path);  // the failed writes left nothing behind
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].time, ros::TIME_MIN);
  EXPECT_EQ(read[1].time, ros::Time(2, 0));
}

TEST(BagWriter, AFullDiskIsAnError)
{
  if (access("/dev/full", W_OK) == 0)
  {
    try
    {
      BagWriter bag("/dev/full");
      FAIL() << "writing the header to /dev/full succeeded";
    }
    catch (const rosbag::BagIOException& e)
    {
      EXPECT_NE(std::string(e.what()).find(std::strerror(ENOSPC)), std::string::npos) << e.what();
    }
  }

  // A file that cannot grow past 64 KB (the file size limit, the same errors as a
  // full disk for write(2)): a chunk fails in the middle of the run.
  const std::string path = tempPath("full.bag");
  rlimit saved;
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  if (saved.rlim_cur != RLIM_INFINITY && saved.rlim_cur < (1u << 20))
    GTEST_SKIP() << "a file size limit is already set";
  const auto old_handler = signal(SIGXFSZ, SIG_IGN);
  rlimit limited = saved;
  limited.rlim_cur = 64 * 1024;
  std::string error;
  std::size_t written = 0;
  {
    BagWriter bag(path);
    bag.setChunkThreshold(16 * 1024);
    std_msgs::String text;
    text.data.assign(1000, 'x');
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limited), 0);
    try
    {
      for (; written < 1000; ++written)
        bag.write("/t", ros::Time(1, written), text);
    }
    catch (const rosbag::BagIOException& e)
    {
      error = e.what();
    }
    // Everything after the failure fails too, and close() only closes the file.
    EXPECT_THROW(bag.write("/t", ros::Time(5, 0), text), rosbag::BagIOException);
    EXPECT_NO_THROW(bag.close());
    setrlimit(RLIMIT_FSIZE, &saved);
  }
  signal(SIGXFSZ, old_handler);
  EXPECT_FALSE(error.empty());
  EXPECT_LT(written, 100u);
  EXPECT_NE(error.find(path), std::string::npos) << error;
  // The bag is left unindexed: rosbag refuses it rather than read a partial index.
  rosbag::Bag bag;
  EXPECT_THROW(bag.open(path, rosbag::bagmode::Read), rosbag::BagException);
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
