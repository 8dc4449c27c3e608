#pragma once
// Thread priorities for bisnavd (issue 7, "the control thread never pays for the clients").
//  * setCurrentThreadFifo(p): SCHED_FIFO priority p (1..99) for the calling thread. Needs
//    CAP_SYS_NICE (root, or an RLIMIT_RTPRIO >= p); returns the error otherwise and the caller
//    logs it and keeps SCHED_OTHER (fallback).
//  * setCurrentThreadNice(n): nice value n (0..19) of the calling thread only (setpriority on its
//    thread id; Linux nice values are per thread). Raising nice never needs privileges.
//  * PiMutex: a BasicLockable pthread mutex with priority inheritance (PTHREAD_PRIO_INHERIT), for
//    the few locks the real-time control thread shares with lower-priority threads (the telemetry
//    frame slot): a preempted low-priority holder is boosted instead of delaying the control tick.
// Thread-safety: the functions affect the calling thread only; PiMutex is a mutex.
#include <pthread.h>

#include <string>

#include "navigation/core/result.hpp"

namespace bisnav {

Status setCurrentThreadFifo(int priority);
Status setThreadFifo(pthread_t thread, int priority);  // another thread of this process
Status setCurrentThreadNice(int nice);
// "SCHED_FIFO 10" / "SCHED_OTHER nice 5": the calling thread's policy, for log lines.
std::string currentThreadSchedule();

class PiMutex {
 public:
  PiMutex();
  ~PiMutex();
  PiMutex(const PiMutex&) = delete;
  PiMutex& operator=(const PiMutex&) = delete;
  void lock();
  void unlock();
  bool try_lock();

 private:
  pthread_mutex_t m_;
};

}  // namespace bisnav
