#include "uvms/replay/log_reader.h"

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace uvms::replay {
namespace {

constexpr uint32_t kMagic = 0xEDA1DA01u;
constexpr int kHeaderBytes = 4 + 8 + 8 + 4 + 4;
constexpr int32_t kMaxChannelLength = 255;  // LCM's limit is 63; be generous

uint64_t BigEndian(const unsigned char* p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

}  // namespace

LogReader::LogReader(const std::string& path, bool follow) : path_(path), follow_(follow) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    Fail("no such file; give an LCM log written by lcm-logger (e.g. RUN/run.lcm)");
    return;
  }
  if (fs::is_directory(path, ec)) {
    Fail("is a directory; give an LCM log file");
    return;
  }
  errno = 0;
  in_.open(path, std::ios::binary);
  if (!in_) {
    Fail(std::string("cannot be read (") + std::strerror(errno) + "); check its permissions");
    return;
  }
  size_ = static_cast<int64_t>(fs::file_size(path, ec));
  if (size_ == 0 && !follow_) Fail("is empty (0 bytes): no events; was the logger ever started?");
}

void LogReader::SeekTo(int64_t offset) {
  offset_ = offset;
  last_eventnum_ = -1;
  in_.clear();
  in_.seekg(offset_);
}

bool LogReader::Refresh() {
  if (!error_.empty()) return false;
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto size = fs::file_size(path_, ec);
  if (ec) return Fail("cannot be read any more (" + ec.message() + ")");
  if (static_cast<int64_t>(size) < size_) {
    return Fail("shrank from " + std::to_string(size_) + " to " + std::to_string(size) +
                " bytes while being read; was it replaced by another run?");
  }
  size_ = static_cast<int64_t>(size);
  in_.clear();
  in_.seekg(offset_);  // also drops what the stream buffered of the old end
  if (!in_) return Fail("read error at byte " + std::to_string(offset_));
  if (size_ == 0 && !follow_) return Fail("is empty (0 bytes): no events; was the logger ever started?");
  return true;
}

bool LogReader::Fail(const std::string& what) {
  error_ = path_ + ": " + what;
  return false;
}

const LogEvent* LogReader::Next() {
  if (!error_.empty() || offset_ >= size_) return nullptr;
  const std::string after =
      " (after " + std::to_string(events_) + " whole event(s), at byte " + std::to_string(offset_) +
      " of " + std::to_string(size_) + ")";
  const int64_t left = size_ - offset_;
  unsigned char h[kHeaderBytes];
  const std::string not_a_log = "not an LCM log: it does not start with an event header (magic "
                                "0xEDA1DA01); give a file written by lcm-logger";
  if (follow_ && left < kHeaderBytes) return nullptr;  // the logger is writing the next header
  if (events_ == 0 && left < 4) {
    Fail(not_a_log);
    return nullptr;
  }
  if (left < kHeaderBytes) {
    in_.read(reinterpret_cast<char*>(h), 4);
    if (events_ == 0 && (!in_ || BigEndian(h, 4) != kMagic)) {
      Fail(not_a_log);
      return nullptr;
    }
    Fail("truncated: the file ends inside an event header" + after +
         "; a logger killed while writing leaves this, the events before it are whole");
    return nullptr;
  }
  in_.read(reinterpret_cast<char*>(h), kHeaderBytes);
  if (!in_) {
    Fail("read error" + after);
    return nullptr;
  }
  if (BigEndian(h, 4) != kMagic) {
    Fail(events_ == 0 ? not_a_log : "corrupted: no event header (magic 0xEDA1DA01)" + after);
    return nullptr;
  }
  const auto eventnum = static_cast<int64_t>(BigEndian(h + 4, 8));
  const auto timestamp = static_cast<int64_t>(BigEndian(h + 12, 8));
  const auto channel_len = static_cast<int32_t>(BigEndian(h + 20, 4));
  const auto data_len = static_cast<int32_t>(BigEndian(h + 24, 4));
  if (channel_len < 1 || channel_len > kMaxChannelLength) {
    Fail("corrupted: channel name length " + std::to_string(channel_len) + " is not in [1, " +
         std::to_string(kMaxChannelLength) + "]" + after);
    return nullptr;
  }
  if (data_len < 0) {
    Fail("corrupted: negative data length " + std::to_string(data_len) + after);
    return nullptr;
  }
  if (eventnum <= last_eventnum_) {
    Fail("corrupted: event number " + std::to_string(eventnum) + " after " +
         std::to_string(last_eventnum_) + " (they only increase)" + after);
    return nullptr;
  }
  const int64_t body = static_cast<int64_t>(channel_len) + data_len;
  if (follow_ && body > left - kHeaderBytes) {
    in_.seekg(offset_);  // the event is not whole yet: read its header again next time
    return nullptr;
  }
  if (body > left - kHeaderBytes) {
    Fail("truncated or corrupted: the event declares " + std::to_string(body) + " bytes, " +
         std::to_string(left - kHeaderBytes) + " remain" + after +
         "; a logger killed while writing leaves a cut last event, the events before it are whole");
    return nullptr;
  }
  buffer_.resize(static_cast<size_t>(body));
  in_.read(buffer_.data(), body);
  if (!in_) {
    Fail("read error" + after);
    return nullptr;
  }
  offset_ += kHeaderBytes + body;
  ++events_;
  last_eventnum_ = eventnum;
  event_.eventnum = eventnum;
  event_.timestamp = timestamp;
  event_.channel.assign(buffer_.data(), static_cast<size_t>(channel_len));
  event_.datalen = data_len;
  event_.data = buffer_.data() + channel_len;
  return &event_;
}

}  // namespace uvms::replay
