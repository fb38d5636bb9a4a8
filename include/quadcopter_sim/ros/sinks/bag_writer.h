// A small writer of ROS bag files (format 2.0, uncompressed chunks), for the offline
// simulator. It writes the same file as rosbag::Bag in Write mode for the same
// sequence of write() calls (same records, same order, same bytes), but builds each
// chunk in memory and writes it with one system call: rosbag_storage's writer seeks
// to the end of the file before every record, which costs several system calls per
// message (docs/benchmarks.md, "Offline rate").
//
// File layout written (all integers little-endian; a "record" is
//   u32 header_len, header (fields "name=value", each prefixed by its u32 length),
//   u32 data_len, data):
//
//   "#ROSBAG V2.0\n"
//   bag header record   op=0x03: index_pos (u64), conn_count (u32), chunk_count (u32);
//                       data: spaces, so that header + data are 4096 bytes. Written
//                       with index_pos = 0 at open() and rewritten at close().
//   for each chunk:
//     chunk record      op=0x05: compression="none", size (u32, of the data); data:
//       connection record (op=0x07) of each connection the first time it is written
//       message data records (op=0x02: conn (u32), time (u32 sec, u32 nsec));
//                       data: the serialised message
//     index data record op=0x04 per connection in the chunk (by id): ver=1, conn,
//                       count; data: count x (u32 sec, u32 nsec, u32 offset of the
//                       message record from the start of the chunk's data), by time
//   index_pos ->
//   connection records  op=0x07: conn (u32), topic; data: a header with the fields
//                       md5sum, message_definition, type (what rosbag::Bag::write
//                       writes when it is given no connection header: no callerid,
//                       no latching)
//   chunk info records  op=0x06 per chunk: ver=1, chunk_pos (u64), start_time,
//                       end_time (u32 sec, u32 nsec), count (u32); data: count x
//                       (u32 conn, u32 number of messages in the chunk), by id
//
// Header fields are written in the order of their names (as rosbag's std::map).
// Connection ids are given in the order of the first write on each connection.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <ros/message_traits.h>
#include <ros/serialization.h>
#include <ros/time.h>
#include <rosbag/exceptions.h>

namespace quadcopter_sim
{
namespace ros_adapter
{
class BagWriter;

/// A topic of a BagWriter with its message type; from BagWriter::connection().
template <class M>
class BagConnection
{
 public:
  BagConnection() = default;
  /// Which of its writer's connections (the same for the same topic).
  std::uint32_t index() const { return index_; }

 private:
  friend class BagWriter;
  explicit BagConnection(std::uint32_t index) : index_(index) {}
  std::uint32_t index_ = UINT32_MAX;
};

/// Writes a bag file in one thread. Errors are reported as rosbag::Bag reports them:
/// rosbag::BagIOException (open and write failures, e.g. a full disk) and
/// rosbag::BagException (a record time before ros::TIME_MIN, one topic with two
/// types). The file is complete only after close() returned: until then its
/// header says "unindexed" (index_pos = 0), and after a failed write it stays so,
/// so that readers refuse it rather than read a partial index.
class BagWriter
{
 public:
  static constexpr std::uint32_t kDefaultChunkThreshold = 768 * 1024;  ///< as rosbag::Bag

  BagWriter() = default;
  /// Opens `path` for writing (see open()).
  explicit BagWriter(const std::string& path);
  /// Closes the bag; an error is swallowed here: call close() to see it.
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// Creates or truncates `path` and writes the version line and the bag header
  /// (closing the bag open before, if any). Throws rosbag::BagIOException.
  void open(const std::string& path);
  /// Writes the last chunk, the connection and chunk info records and the final bag
  /// header, and closes the file. Throws rosbag::BagIOException on an error (the file
  /// is closed all the same). Does nothing when no bag is open; after a failed write
  /// it only closes the file.
  void close();
  bool isOpen() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }

  /// A chunk is written when its data exceed this many bytes (after the message that
  /// made it exceed them). Changing it ends the current chunk, as in rosbag::Bag.
  void setChunkThreshold(std::uint32_t bytes);
  std::uint32_t chunkThreshold() const { return chunk_threshold_; }

  /// The connection for `topic` with message type M (the same one for the same topic
  /// and type; for the whole life of the writer, across open()/close()). Throws
  /// rosbag::BagException if `topic` already has another type.
  template <class M>
  BagConnection<M> connection(const std::string& topic)
  {
    namespace traits = ros::message_traits;
    return BagConnection<M>(
        findOrAddConnection(topic, traits::datatype<M>(), traits::md5sum<M>(), traits::definition<M>()));
  }

  /// Appends `message` with record time `time` (>= ros::TIME_MIN) on `connection`.
  /// The message is serialised straight into the chunk buffer: once the buffers have
  /// grown to the chunk size, no allocation per message (one per chunk, its chunk
  /// info). A chunk, with its index records, is written with one write(2).
  template <class M>
  void write(const BagConnection<M>& connection, const ros::Time& time, const M& message)
  {
    const std::uint32_t length = ros::serialization::serializationLength(message);
    std::uint8_t* data = reserveMessage(connection.index_, time, length);
    ros::serialization::OStream stream(data, length);
    ros::serialization::serialize(stream, message);
    commitMessage(connection.index_, time, length);
  }

  /// The same, by topic (a linear search of the connections).
  template <class M>
  void write(const std::string& topic, const ros::Time& time, const M& message)
  {
    write(connection<M>(topic), time, message);
  }

  /// Bytes written to the file so far (the current chunk is not yet among them).
  std::uint64_t fileSize() const { return file_offset_; }

 private:
  static constexpr std::uint32_t kUnassigned = UINT32_MAX;

  struct IndexEntry
  {
    ros::Time time;
    std::uint32_t offset;  ///< of the message data record in the chunk's data
  };

  struct Connection
  {
    std::string topic, datatype, md5sum;
    std::vector<std::uint8_t> header;  ///< the connection header fields (md5sum, message_definition, type)
    std::uint32_t id = kUnassigned;    ///< in the open file; given at the first write
    std::vector<IndexEntry> index;     ///< the entries of the current chunk (capacity kept)
    bool index_unsorted = false;       ///< an entry was earlier than the one before
  };

  struct ChunkInfo
  {
    std::uint64_t position;  ///< of the chunk record in the file
    ros::Time start, end;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> counts;  ///< (connection id, messages), by id
  };

  std::uint32_t findOrAddConnection(const std::string& topic, const char* datatype, const char* md5sum,
                                    const char* definition);
  /// Checks that a message can be written and makes room for it in the chunk buffer;
  /// returns where its serialised data go. Nothing is recorded until commitMessage().
  std::uint8_t* reserveMessage(std::uint32_t connection, const ros::Time& time, std::uint32_t length);
  /// Records the message serialised at the place reserveMessage() returned: the
  /// connection record (first use), the message record header, the index entry; ends
  /// the chunk when it exceeds the threshold.
  void commitMessage(std::uint32_t connection, const ros::Time& time, std::uint32_t length);
  std::uint32_t connectionRecordSize(const Connection& connection) const;
  void reserve(std::size_t bytes);
  std::uint8_t* putConnectionRecord(std::uint8_t* p, const Connection& connection) const;
  /// The bag header record; index_pos 0: unindexed (and no counts).
  void putBagHeader(std::uint8_t* record, std::uint64_t index_pos) const;
  /// Writes the chunk record and its index data records.
  void writeChunk();
  /// The last chunk, the index and the final bag header.
  void finish();
  /// write(2) until everything is written; throws rosbag::BagIOException.
  void writeAll(const std::uint8_t* data, std::size_t size);
  /// Marks the bag failed and throws rosbag::BagIOException("<what>: <strerror(error)>").
  [[noreturn]] void fail(int error, const std::string& what);

  std::string path_;
  int fd_ = -1;
  bool failed_ = false;  ///< a write failed: the file is left unindexed
  std::uint32_t chunk_threshold_ = kDefaultChunkThreshold;
  std::uint64_t file_offset_ = 0;  ///< bytes written to the file

  std::vector<Connection> connections_;
  std::uint32_t assigned_ = 0;           ///< connection ids given in the open file
  std::vector<std::uint32_t> by_id_;     ///< connections_ index of each id
  std::vector<std::uint32_t> in_chunk_;  ///< connections with messages in the current chunk
  std::vector<ChunkInfo> chunks_;

  // The current chunk: the chunk record's header is kept free at the front of the
  // buffer and filled in when the chunk is written, then the index data records
  // are appended after the chunk's data, and all of it goes out in one write.
  std::unique_ptr<std::uint8_t[]> buffer_;
  std::size_t capacity_ = 0, size_ = 0;
  bool chunk_open_ = false;
  ChunkInfo chunk_;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
