#include "app/journal_sink.hpp"

#include <sys/uio.h>
#include <syslog.h>
#define SD_JOURNAL_SUPPRESS_LOCATION
#include <systemd/sd-journal.h>

#include <array>
#include <cctype>
#include <vector>

namespace jointd::app {

namespace {

bool name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-';
}

// The word after `subject` (e.g. "joint ") at the start of the message or of a clause, when it is
// followed by what `ends` accepts; quotes around it are dropped.
template <typename Ends>
std::string word_after(std::string_view message, std::string_view subject, Ends ends) {
  for (std::size_t at = message.find(subject); at != std::string_view::npos;
       at = message.find(subject, at + 1)) {
    if (at > 0 && message[at - 1] != ' ' && message[at - 1] != '(') continue;
    std::size_t begin = at + subject.size();
    const bool quoted = begin < message.size() && message[begin] == '\'';
    if (quoted) ++begin;
    std::size_t end = begin;
    while (end < message.size() && name_char(message[end])) ++end;
    if (end == begin) continue;
    std::size_t after = end;
    if (quoted) {
      if (after >= message.size() || message[after] != '\'') continue;
      ++after;
    }
    if (ends(message.substr(begin, end - begin), message.substr(after), quoted)) {
      return std::string(message.substr(begin, end - begin));
    }
  }
  return {};
}

int priority_of(spdlog::level::level_enum level) {
  static constexpr std::array<int, 7> kPriorities{LOG_DEBUG, LOG_DEBUG, LOG_INFO, LOG_WARNING,
                                                  LOG_ERR,   LOG_CRIT,  LOG_INFO};
  return kPriorities[static_cast<std::size_t>(level)];
}

class JournalSink final : public spdlog::sinks::base_sink<std::mutex> {
 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    const std::string_view message(msg.payload.data(), msg.payload.size());
    const JournalFields fields = journal_fields(message);
    std::vector<std::string> lines{"MESSAGE=" + std::string(message),
                                   "PRIORITY=" + std::to_string(priority_of(msg.level)),
                                   "SYSLOG_IDENTIFIER=jointd"};
    if (!fields.joint.empty()) lines.push_back("JOINT=" + fields.joint);
    if (!fields.board.empty()) lines.push_back("BOARD=" + fields.board);
    std::vector<iovec> vectors;
    for (std::string& line : lines) vectors.push_back({line.data(), line.size()});
    sd_journal_sendv(vectors.data(), static_cast<int>(vectors.size()));
  }
  void flush_() override {}
};

}  // namespace

JournalFields journal_fields(std::string_view message) {
  // "joint knee: ..." or "joint 'knee' ...": a name then a colon, or quoted ("joint names" is
  // no joint's).
  const auto joint_ends = [](std::string_view, std::string_view rest, bool quoted) {
    return quoted || (!rest.empty() && rest.front() == ':');
  };
  // "board 2: ..." or "board 2 ...": a number.
  const auto board_ends = [](std::string_view word, std::string_view rest, bool) {
    for (const char c : word) {
      if (std::isdigit(static_cast<unsigned char>(c)) == 0) return false;
    }
    return rest.empty() || rest.front() == ':' || rest.front() == ' ' || rest.front() == ',';
  };
  return {word_after(message, "joint ", joint_ends), word_after(message, "board ", board_ends)};
}

std::shared_ptr<spdlog::sinks::sink> make_journal_sink() {
  return std::make_shared<JournalSink>();
}

}  // namespace jointd::app
