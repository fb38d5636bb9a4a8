// The bag writer: record layout in include/quadcopter_sim/ros/sinks/bag_writer.h.
#include "quadcopter_sim/ros/sinks/bag_writer.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <exception>
#include <utility>

#include <fcntl.h>
#include <unistd.h>

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
// Record opcodes (the "op" field).
constexpr std::uint8_t kOpMessageData = 0x02, kOpBagHeader = 0x03, kOpIndexData = 0x04, kOpChunk = 0x05,
                       kOpChunkInfo = 0x06, kOpConnection = 0x07;
constexpr std::uint32_t kIndexVersion = 1, kChunkInfoVersion = 1;
constexpr char kVersionLine[] = "#ROSBAG V2.0\n";
constexpr std::size_t kVersionLineSize = sizeof(kVersionLine) - 1;
// The bag header record is padded so that its header and data are 4096 bytes, so
// that rewriting it at close() (with the real index_pos) does not move anything.
constexpr std::uint32_t kBagHeaderLength = 4096;

// Sizes of the fixed records: a field is u32 length + "name=" + value.
constexpr std::uint32_t field(std::size_t name, std::size_t value)
{
  return static_cast<std::uint32_t>(4 + name + 1 + value);
}
// Chunk: compression=none, op, size.
constexpr std::uint32_t kChunkHeaderFields = field(11, 4) + field(2, 1) + field(4, 4);
constexpr std::size_t kChunkRecordPrefix = 4 + kChunkHeaderFields + 4;  // header_len, header, data_len
// Message data: conn, op, time.
constexpr std::uint32_t kMessageHeaderFields = field(4, 4) + field(2, 1) + field(4, 8);
constexpr std::size_t kMessageRecordPrefix = 4 + kMessageHeaderFields + 4;
// Index data: conn, count, op, ver.
constexpr std::uint32_t kIndexHeaderFields = field(4, 4) + field(5, 4) + field(2, 1) + field(3, 4);
constexpr std::size_t kIndexEntrySize = 12;
// Chunk info: chunk_pos, count, end_time, op, start_time, ver.
constexpr std::uint32_t kChunkInfoHeaderFields =
    field(9, 8) + field(5, 4) + field(8, 8) + field(2, 1) + field(10, 8) + field(3, 4);
// Bag header: chunk_count, conn_count, index_pos, op.
constexpr std::uint32_t kBagHeaderFields = field(11, 4) + field(10, 4) + field(9, 8) + field(2, 1);
static_assert(kBagHeaderFields < kBagHeaderLength, "the bag header fits");
constexpr std::size_t kBagHeaderRecordSize = 4 + kBagHeaderLength + 4;

// Writes little-endian integers and fields at p and returns the end. The bag format
// is little-endian, as is every platform ROS 1 serialises on (roscpp's serialisation
// copies integers as they are in memory too).
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "bags are little-endian");

std::uint8_t* put(std::uint8_t* p, const void* data, std::size_t size)
{
  std::memcpy(p, data, size);
  return p + size;
}

std::uint8_t* putU32(std::uint8_t* p, std::uint32_t value)
{
  return put(p, &value, 4);
}

std::uint8_t* putTime(std::uint8_t* p, const ros::Time& time)
{
  return putU32(putU32(p, time.sec), time.nsec);
}

/// A header field: u32 length of "name=value", then "name=value".
std::uint8_t* putField(std::uint8_t* p, const char* name, const void* value, std::size_t size)
{
  const std::size_t name_size = std::strlen(name);
  p = putU32(p, static_cast<std::uint32_t>(name_size + 1 + size));
  p = put(p, name, name_size);
  *p++ = '=';
  return put(p, value, size);
}

std::uint8_t* putField(std::uint8_t* p, const char* name, std::uint8_t value)
{
  return putField(p, name, &value, 1);
}

std::uint8_t* putFieldU32(std::uint8_t* p, const char* name, std::uint32_t value)
{
  return putField(p, name, &value, 4);
}

std::uint8_t* putFieldU64(std::uint8_t* p, const char* name, std::uint64_t value)
{
  return putField(p, name, &value, 8);
}

std::uint8_t* putFieldTime(std::uint8_t* p, const char* name, const ros::Time& time)
{
  const std::uint32_t value[2] = { time.sec, time.nsec };
  return putField(p, name, value, 8);
}

void appendField(std::vector<std::uint8_t>* out, const char* name, const std::string& value)
{
  const std::size_t at = out->size();
  out->resize(at + field(std::strlen(name), value.size()));
  putField(out->data() + at, name, value.data(), value.size());
}
}  // namespace

BagWriter::BagWriter(const std::string& path)
{
  open(path);
}

BagWriter::~BagWriter()
{
  try
  {
    close();
  }
  catch (...)
  {
    // Reported only to a caller of close().
  }
}

void BagWriter::fail(int error, const std::string& what)
{
  failed_ = true;
  throw rosbag::BagIOException(what + ": " + std::strerror(error));
}

void BagWriter::open(const std::string& path)
{
  close();
  path_ = path;
  failed_ = false;
  file_offset_ = 0;
  assigned_ = 0;
  by_id_.clear();
  in_chunk_.clear();
  chunks_.clear();
  chunk_open_ = false;
  for (Connection& connection : connections_)
  {
    connection.id = kUnassigned;
    connection.index.clear();
    connection.index_unsorted = false;
  }
  size_ = 0;
  if (!buffer_)
    reserve(chunk_threshold_ + (64u << 10));
  size_ = kChunkRecordPrefix;

  // 0666 less the umask, as fopen(3) (which rosbag uses) creates files.
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0)
  {
    const int error = errno;  // before building the message
    fail(error, "cannot open the bag " + path_ + " for writing");
  }
  // The version line and the bag header, unindexed (index_pos = 0) until close().
  std::uint8_t start[kVersionLineSize + kBagHeaderRecordSize];
  std::memcpy(start, kVersionLine, kVersionLineSize);
  putBagHeader(start + kVersionLineSize, 0);
  writeAll(start, sizeof(start));
}

void BagWriter::putBagHeader(std::uint8_t* record, std::uint64_t index_pos) const
{
  const bool final = index_pos != 0;
  std::uint8_t* p = putU32(record, kBagHeaderFields);
  p = putFieldU32(p, "chunk_count", final ? static_cast<std::uint32_t>(chunks_.size()) : 0);
  p = putFieldU32(p, "conn_count", final ? assigned_ : 0);
  p = putFieldU64(p, "index_pos", index_pos);
  p = putField(p, "op", kOpBagHeader);
  p = putU32(p, kBagHeaderLength - kBagHeaderFields);
  std::memset(p, ' ', kBagHeaderLength - kBagHeaderFields);
}

void BagWriter::writeAll(const std::uint8_t* data, std::size_t size)
{
  while (size > 0)
  {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
    {
      if (n == 0)
        errno = ENOSPC;
      const int error = errno;  // before building the message
      fail(error, "cannot write to the bag " + path_);
    }
    data += n;
    size -= static_cast<std::size_t>(n);
    file_offset_ += static_cast<std::uint64_t>(n);
  }
}

void BagWriter::close()
{
  if (fd_ < 0)
    return;
  std::exception_ptr error;
  if (!failed_)  // after a failed write the file is left unindexed; that error was thrown then
  {
    try
    {
      finish();
    }
    catch (...)
    {
      error = std::current_exception();
    }
  }
  // The descriptor is released whatever happened.
  const int fd = fd_;
  fd_ = -1;
  size_ = kChunkRecordPrefix;
  chunk_open_ = false;
  if (::close(fd) != 0 && !error && !failed_)
  {
    const int code = errno;  // before building the message
    try
    {
      fail(code, "cannot close the bag " + path_);
    }
    catch (...)
    {
      error = std::current_exception();
    }
  }
  if (error)
    std::rethrow_exception(error);
}

void BagWriter::finish()
{
  if (chunk_open_)
    writeChunk();

  // The index: every connection record (by id), then a chunk info record per chunk.
  const std::uint64_t index_pos = file_offset_;
  size_ = 0;  // the buffer's content is written
  std::size_t tail = 0;
  for (const std::uint32_t c : by_id_)
    tail += connectionRecordSize(connections_[c]);
  for (const ChunkInfo& chunk : chunks_)
    tail += 4 + kChunkInfoHeaderFields + 4 + 8 * chunk.counts.size();
  reserve(tail);
  std::uint8_t* p = buffer_.get();
  for (const std::uint32_t c : by_id_)
    p = putConnectionRecord(p, connections_[c]);
  for (const ChunkInfo& chunk : chunks_)
  {
    p = putU32(p, kChunkInfoHeaderFields);
    p = putFieldU64(p, "chunk_pos", chunk.position);
    p = putFieldU32(p, "count", static_cast<std::uint32_t>(chunk.counts.size()));
    p = putFieldTime(p, "end_time", chunk.end);
    p = putField(p, "op", kOpChunkInfo);
    p = putFieldTime(p, "start_time", chunk.start);
    p = putFieldU32(p, "ver", kChunkInfoVersion);
    p = putU32(p, static_cast<std::uint32_t>(8 * chunk.counts.size()));
    for (const auto& count : chunk.counts)
      p = putU32(putU32(p, count.first), count.second);
  }
  writeAll(buffer_.get(), static_cast<std::size_t>(p - buffer_.get()));

  // Now the bag header, over the first one (the same size), pointing at the index.
  std::uint8_t record[kBagHeaderRecordSize];
  putBagHeader(record, index_pos);
  std::size_t done = 0;
  while (done < sizeof(record))
  {
    const ssize_t n = ::pwrite(fd_, record + done, sizeof(record) - done, static_cast<off_t>(kVersionLineSize + done));
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
    {
      if (n == 0)
        errno = EIO;
      const int error = errno;  // before building the message
      fail(error, "cannot write the header of the bag " + path_);
    }
    done += static_cast<std::size_t>(n);
  }
}

void BagWriter::setChunkThreshold(std::uint32_t bytes)
{
  if (fd_ >= 0 && !failed_ && chunk_open_)
    writeChunk();
  chunk_threshold_ = bytes;
}

std::uint32_t BagWriter::findOrAddConnection(const std::string& topic, const char* datatype, const char* md5sum,
                                             const char* definition)
{
  for (std::uint32_t i = 0; i < connections_.size(); ++i)
  {
    const Connection& c = connections_[i];
    if (c.topic != topic)
      continue;
    if (c.datatype != datatype || c.md5sum != md5sum)
      throw rosbag::BagException("the bag already has " + topic + " of type " + c.datatype + ", not " + datatype);
    return i;
  }
  Connection c;
  c.topic = topic;
  c.datatype = datatype;
  c.md5sum = md5sum;
  // The connection header of rosbag::Bag::write without one given: these three
  // fields, by name.
  appendField(&c.header, "md5sum", c.md5sum);
  appendField(&c.header, "message_definition", definition);
  appendField(&c.header, "type", c.datatype);
  connections_.push_back(std::move(c));
  return static_cast<std::uint32_t>(connections_.size() - 1);
}

std::uint8_t* BagWriter::putConnectionRecord(std::uint8_t* p, const Connection& connection) const
{
  p = putU32(p, field(4, 4) + field(2, 1) + field(5, connection.topic.size()));
  p = putFieldU32(p, "conn", connection.id);
  p = putField(p, "op", kOpConnection);
  p = putField(p, "topic", connection.topic.data(), connection.topic.size());
  p = putU32(p, static_cast<std::uint32_t>(connection.header.size()));
  return put(p, connection.header.data(), connection.header.size());
}

std::uint32_t BagWriter::connectionRecordSize(const Connection& connection) const
{
  return 4 + field(4, 4) + field(2, 1) + field(5, connection.topic.size()) + 4 +
         static_cast<std::uint32_t>(connection.header.size());
}

void BagWriter::reserve(std::size_t bytes)
{
  if (size_ + bytes <= capacity_)
    return;
  const std::size_t capacity = std::max(size_ + bytes, 2 * capacity_);
  std::unique_ptr<std::uint8_t[]> bigger(new std::uint8_t[capacity]);
  if (size_ > 0)
    std::memcpy(bigger.get(), buffer_.get(), size_);
  buffer_ = std::move(bigger);
  capacity_ = capacity;
}

std::uint8_t* BagWriter::reserveMessage(std::uint32_t connection, const ros::Time& time, std::uint32_t length)
{
  if (fd_ < 0)
    throw rosbag::BagIOException("cannot write: the bag is not open");
  if (failed_)
    throw rosbag::BagIOException("cannot write: an earlier write to " + path_ + " failed");
  if (connection >= connections_.size())
    throw rosbag::BagException("a connection of another BagWriter");
  if (time < ros::TIME_MIN)
    throw rosbag::BagException("Tried to insert a message with time less than ros::TIME_MIN");
  const Connection& c = connections_[connection];
  const std::size_t before = c.id == kUnassigned ? connectionRecordSize(c) : 0;
  // The chunk's offsets are 32-bit.
  if (size_ - kChunkRecordPrefix + before + kMessageRecordPrefix + length > UINT32_MAX)
    throw rosbag::BagException("a message too large for a chunk of a bag");
  reserve(before + kMessageRecordPrefix + length);
  return buffer_.get() + size_ + before + kMessageRecordPrefix;
}

void BagWriter::commitMessage(std::uint32_t connection, const ros::Time& time, std::uint32_t length)
{
  Connection& c = connections_[connection];
  if (!chunk_open_)
  {
    chunk_open_ = true;
    chunk_.position = file_offset_;
    chunk_.start = chunk_.end = time;
  }
  std::uint8_t* p = buffer_.get() + size_;
  if (c.id == kUnassigned)
  {
    // First message of the connection in this file: its connection record goes into
    // the chunk just before it (and again into the index at close()).
    c.id = assigned_++;
    by_id_.push_back(connection);
    p = putConnectionRecord(p, c);
  }
  if (c.index.empty())
    in_chunk_.push_back(connection);
  else if (time < c.index.back().time)
    c.index_unsorted = true;
  c.index.push_back({ time, static_cast<std::uint32_t>(p - buffer_.get() - kChunkRecordPrefix) });
  if (time > chunk_.end)
    chunk_.end = time;
  else if (time < chunk_.start)
    chunk_.start = time;

  p = putU32(p, kMessageHeaderFields);
  p = putFieldU32(p, "conn", c.id);
  p = putField(p, "op", kOpMessageData);
  p = putFieldTime(p, "time", time);
  p = putU32(p, length);
  size_ = static_cast<std::size_t>(p - buffer_.get()) + length;  // the data are already in place

  if (size_ - kChunkRecordPrefix > chunk_threshold_)
    writeChunk();
}

void BagWriter::writeChunk()
{
  const auto data_size = static_cast<std::uint32_t>(size_ - kChunkRecordPrefix);
  std::uint8_t* p = putU32(buffer_.get(), kChunkHeaderFields);
  p = putField(p, "compression", "none", 4);
  p = putField(p, "op", kOpChunk);
  p = putFieldU32(p, "size", data_size);
  putU32(p, data_size);  // data_len: uncompressed, so the same as size

  // The index data records, one per connection of the chunk by id, each with its
  // entries by time (stable: equal times keep their order, as in rosbag's multiset).
  auto by_id = [this](std::uint32_t a, std::uint32_t b) { return connections_[a].id < connections_[b].id; };
  std::sort(in_chunk_.begin(), in_chunk_.end(), by_id);
  std::size_t index_size = 0;
  for (const std::uint32_t i : in_chunk_)
    index_size += 4 + kIndexHeaderFields + 4 + kIndexEntrySize * connections_[i].index.size();
  reserve(index_size);
  p = buffer_.get() + size_;
  chunk_.counts.clear();
  for (const std::uint32_t i : in_chunk_)
  {
    Connection& c = connections_[i];
    if (c.index_unsorted)
      std::stable_sort(c.index.begin(), c.index.end(),
                       [](const IndexEntry& a, const IndexEntry& b) { return a.time < b.time; });
    const auto count = static_cast<std::uint32_t>(c.index.size());
    p = putU32(p, kIndexHeaderFields);
    p = putFieldU32(p, "conn", c.id);
    p = putFieldU32(p, "count", count);
    p = putField(p, "op", kOpIndexData);
    p = putFieldU32(p, "ver", kIndexVersion);
    p = putU32(p, static_cast<std::uint32_t>(kIndexEntrySize * count));
    for (const IndexEntry& e : c.index)
      p = putU32(putTime(p, e.time), e.offset);
    chunk_.counts.emplace_back(c.id, count);
    c.index.clear();
    c.index_unsorted = false;
  }
  in_chunk_.clear();
  size_ = static_cast<std::size_t>(p - buffer_.get());

  // One write for the chunk and its index records.
  writeAll(buffer_.get(), size_);
  chunks_.push_back(chunk_);
  size_ = kChunkRecordPrefix;
  chunk_open_ = false;
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
