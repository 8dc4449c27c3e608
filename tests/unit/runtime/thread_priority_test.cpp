// server/runtime/thread_priority.hpp: nice per thread, SCHED_FIFO with a clear error, PiMutex.
#include "server/runtime/thread_priority.hpp"

#include <gtest/gtest.h>

#include <mutex>
#include <thread>

namespace bisnav {
namespace {

TEST(ThreadPriority, NiceAffectsTheCallingThreadOnly) {
  const std::string before = currentThreadSchedule();
  std::string inside;
  std::thread t([&] {
    ASSERT_TRUE(setCurrentThreadNice(7).ok());
    inside = currentThreadSchedule();
  });
  t.join();
  EXPECT_EQ(inside, "SCHED_OTHER nice 7");
  EXPECT_EQ(currentThreadSchedule(), before);
  EXPECT_FALSE(setCurrentThreadNice(40).ok());
}

TEST(ThreadPriority, FifoEitherWorksOrSaysWhy) {
  std::thread t([] {
    const Status st = setCurrentThreadFifo(5);
    if (st.ok()) {
      EXPECT_EQ(currentThreadSchedule(), "SCHED_FIFO 5");
    } else {
      EXPECT_NE(st.error().message.find("SCHED_FIFO 5 not permitted"), std::string::npos) << st.error().message;
    }
  });
  t.join();
  EXPECT_FALSE(setCurrentThreadFifo(0).ok());
  EXPECT_FALSE(setCurrentThreadFifo(100).ok());
}

TEST(ThreadPriority, PiMutexExcludes) {
  PiMutex mu;
  long counter = 0;
  std::thread a([&] {
    for (int i = 0; i < 100000; ++i) {
      std::lock_guard lk(mu);
      ++counter;
    }
  });
  for (int i = 0; i < 100000; ++i) {
    std::lock_guard lk(mu);
    ++counter;
  }
  a.join();
  EXPECT_EQ(counter, 200000);
  ASSERT_TRUE(mu.try_lock());
  mu.unlock();
}

}  // namespace
}  // namespace bisnav
