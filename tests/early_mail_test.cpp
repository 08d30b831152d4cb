// EarlyMail: what reaches a node before its frame has begun there waits for
// that frame, in the order it came; nothing of the present or past waits.
#include "pipeline/early_mail.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace vol2 {
namespace {

struct Part {
  std::uint64_t frame = 0;
  int id = 0;
};
struct Band {
  std::uint64_t frame = 0;
  int id = 0;
};

// What a node handled, as "sender:kind id" in order.
struct Log {
  std::vector<std::string> lines;
  void operator()(int from, const Part& p) { lines.push_back(std::to_string(from) + ":part " + std::to_string(p.id)); }
  void operator()(int from, const Band& b) { lines.push_back(std::to_string(from) + ":band " + std::to_string(b.id)); }
};

TEST(EarlyMail, MessagesOfAFrameNotBegunWaitForItInTheirOrder) {
  EarlyMail<Part, Band> early;
  Part p1{5, 1}, p2{5, 2};
  Band b1{5, 3};
  // frame 4 is the one begun here: frame 5's messages wait
  EXPECT_TRUE(early.hold(4, 11, p1));
  EXPECT_TRUE(early.hold(4, 7, b1));
  EXPECT_TRUE(early.hold(4, 12, p2));
  Log log;
  early.release(4, log);  // frame 4 again (nothing of it was held)
  EXPECT_TRUE(log.lines.empty());
  early.release(5, log);
  EXPECT_EQ(log.lines, (std::vector<std::string>{"11:part 1", "7:band 3", "12:part 2"}));
  log.lines.clear();
  early.release(5, log);  // handed on once only
  EXPECT_TRUE(log.lines.empty());
}

TEST(EarlyMail, ThePresentAndThePastAreNotHeld) {
  EarlyMail<Part> early;
  Part now{9, 1}, past{8, 2};
  EXPECT_FALSE(early.hold(9, 3, now));
  EXPECT_FALSE(early.hold(9, 3, past));
  Log log;
  early.release(9, log);
  EXPECT_TRUE(log.lines.empty());
}

TEST(EarlyMail, DeliverHandsOnNowOrHoldsForItsFrame) {
  EarlyMail<Part> early;
  Log log;
  early.deliver(6, 2, Part{6, 1}, log);  // its frame: handled at once
  early.deliver(6, 3, Part{7, 2}, log);  // the next: held
  EXPECT_EQ(log.lines, (std::vector<std::string>{"2:part 1"}));
  early.release(7, log);
  EXPECT_EQ(log.lines, (std::vector<std::string>{"2:part 1", "3:part 2"}));
}

TEST(EarlyMail, AReleaseKeepsLaterFramesAndDropsEarlierOnes) {
  EarlyMail<Part> early;
  Part a{2, 1}, b{3, 2}, c{4, 3};
  EXPECT_TRUE(early.hold(1, 0, a));
  EXPECT_TRUE(early.hold(1, 0, b));
  EXPECT_TRUE(early.hold(1, 0, c));
  Log log;
  early.release(3, log);  // frame 2 was never begun here (abandoned): its part goes
  EXPECT_EQ(log.lines, (std::vector<std::string>{"0:part 2"}));
  log.lines.clear();
  early.release(4, log);
  EXPECT_EQ(log.lines, (std::vector<std::string>{"0:part 3"}));
}

}  // namespace
}  // namespace vol2
