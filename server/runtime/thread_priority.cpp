#include "server/runtime/thread_priority.hpp"

#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

namespace bisnav {

namespace {
pid_t threadId() { return static_cast<pid_t>(::syscall(SYS_gettid)); }
}  // namespace

Status setCurrentThreadFifo(int priority) { return setThreadFifo(::pthread_self(), priority); }

Status setThreadFifo(pthread_t thread, int priority) {
  if (priority < 1 || priority > 99) {
    return makeError(ErrorCode::kInvalidArgument, "SCHED_FIFO priority " + std::to_string(priority) + " is not in [1, 99]");
  }
  sched_param sp{};
  sp.sched_priority = priority;
  const int rc = ::pthread_setschedparam(thread, SCHED_FIFO, &sp);
  if (rc != 0) {
    return makeError(rc == EPERM ? ErrorCode::kUnavailable : ErrorCode::kInternal,
                     std::string("SCHED_FIFO ") + std::to_string(priority) + " not permitted: " + std::strerror(rc),
                     "needs CAP_SYS_NICE or RLIMIT_RTPRIO >= priority");
  }
  return okStatus();
}

Status setCurrentThreadNice(int nice) {
  if (nice < -20 || nice > 19) return makeError(ErrorCode::kInvalidArgument, "nice " + std::to_string(nice) + " is not in [-20, 19]");
  if (::setpriority(PRIO_PROCESS, static_cast<id_t>(threadId()), nice) != 0) {
    return makeError(ErrorCode::kUnavailable, std::string("setpriority(") + std::to_string(nice) + "): " + std::strerror(errno));
  }
  return okStatus();
}

std::string currentThreadSchedule() {
  int policy = 0;
  sched_param sp{};
  if (::pthread_getschedparam(::pthread_self(), &policy, &sp) != 0) return "unknown";
  if (policy == SCHED_FIFO) return "SCHED_FIFO " + std::to_string(sp.sched_priority);
  if (policy == SCHED_RR) return "SCHED_RR " + std::to_string(sp.sched_priority);
  errno = 0;
  const int n = ::getpriority(PRIO_PROCESS, static_cast<id_t>(threadId()));
  return "SCHED_OTHER nice " + std::to_string(errno == 0 ? n : 0);
}

PiMutex::PiMutex() {
  pthread_mutexattr_t a;
  ::pthread_mutexattr_init(&a);
  ::pthread_mutexattr_setprotocol(&a, PTHREAD_PRIO_INHERIT);
  ::pthread_mutex_init(&m_, &a);
  ::pthread_mutexattr_destroy(&a);
}
PiMutex::~PiMutex() { ::pthread_mutex_destroy(&m_); }
void PiMutex::lock() {
  if (const int rc = ::pthread_mutex_lock(&m_); rc != 0) throw std::system_error(rc, std::generic_category(), "PiMutex::lock");
}
void PiMutex::unlock() { ::pthread_mutex_unlock(&m_); }
bool PiMutex::try_lock() { return ::pthread_mutex_trylock(&m_) == 0; }

}  // namespace bisnav
