// The journal fields of a log line (app/journal_sink.hpp): the joint and the board it is about,
// from the daemon's own phrasing, and nothing from words that only look like one.
#include <gtest/gtest.h>

#include "app/journal_sink.hpp"

namespace jointd::app {
namespace {

TEST(JournalFields, TheJointALineIsAbout) {
  EXPECT_EQ(journal_fields("joint l_knee_pitch: its velocity is not a number at 3.000 s").joint,
            "l_knee_pitch");
  EXPECT_EQ(journal_fields("joint 'r hip': its name cannot name a table file").joint, "");
  EXPECT_EQ(journal_fields("joint 'r_hip': its name cannot name a table file").joint, "r_hip");
  EXPECT_EQ(journal_fields("cannot arm: joint knee: no reading").joint, "knee");
}

TEST(JournalFields, TheBoardALineIsAbout) {
  const JournalFields fields = journal_fields("board 3: heartbeat of another protocol version");
  EXPECT_EQ(fields.board, "3");
  EXPECT_EQ(fields.joint, "");
  EXPECT_EQ(journal_fields("board 12 silent for 40 ms").board, "12");
}

TEST(JournalFields, NoneWhereTheWordsOnlyLookLikeOne) {
  const JournalFields fields = journal_fields(
      "cycle 4 done at 40.0 s; learning joints' RMS [deg]: knee 0.5; joint names "
      "differ; keyboard 2; board x");
  EXPECT_EQ(fields.joint, "");
  EXPECT_EQ(fields.board, "");
}

}  // namespace
}  // namespace jointd::app
