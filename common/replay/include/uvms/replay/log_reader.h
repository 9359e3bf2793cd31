#pragma once
/// A strict reader of LCM log files (the lcm-logger format: per event a big-endian header
/// magic 0xEDA1DA01, int64 event number, int64 timestamp [us], int32 channel length, int32 data
/// length, then the channel name and the data), for every program that reads a log (the tools,
/// and uvms_plant --commands-from through logged_commands.h). Unlike lcm::LogFile (LCM 1.3.1),
/// which skips damage silently and crashes on a huge data length, it stops at the first defect and says what and where: a truncated last event, a missing event
/// header (corrupted bytes), a length out of range, an event number that does not increase.
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace uvms::replay {

/// One event; the same member names as lcm::LogEvent.
struct LogEvent {
  int64_t eventnum = 0;
  int64_t timestamp = 0;
  std::string channel;
  int32_t datalen = 0;
  const void* data = nullptr;  ///< valid until the next Next()
};

class LogReader {
 public:
  /// Opens `path`; error() says why if it cannot (missing, a directory, unreadable, empty).
  /// `follow`: a log that a logger is still appending to (uvms_log2csv --follow): an empty
  /// file is no error, and see Next() and Refresh().
  explicit LogReader(const std::string& path, bool follow = false);
  /// The next event, or nullptr at the end of the file or at a defect (then error() is set).
  /// While following, the file's end, or an event header or event not yet whole at the end,
  /// is no defect: nullptr with error() empty, and nothing of that event is consumed.
  const LogEvent* Next();
  /// Takes the file's size now (it grows while a logger writes it), so that Next() goes on with
  /// what was appended; false if the size cannot be read (error() is set then).
  bool Refresh();
  /// Ends following: from now on an incomplete last event is a defect again (the logger is
  /// done, the file is whole). Call Refresh() after it.
  void StopFollowing() { follow_ = false; }
  /// "" while the file is sound; otherwise one line naming the file, the byte offset, how many
  /// whole events precede the defect and what to do.
  const std::string& error() const { return error_; }
  int64_t events() const { return events_; }  ///< whole events returned so far
  /// The byte offset of the next event (where Next() reads).
  int64_t offset() const { return offset_; }
  /// Reads on from `offset`, the offset() of an event returned before (the event-number
  /// order is checked from there on; events() counts on from where it was).
  void SeekTo(int64_t offset);

 private:
  bool Fail(const std::string& what);
  std::string path_;
  std::ifstream in_;
  bool follow_ = false;
  int64_t size_ = 0;
  int64_t offset_ = 0;
  int64_t events_ = 0;
  int64_t last_eventnum_ = -1;
  std::vector<char> buffer_;
  LogEvent event_;
  std::string error_;
};

}  // namespace uvms::replay
