#include "hal/posix/periodic.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include "hal/posix/posix_clock.hpp"

namespace visforce::hal::posix {
namespace {

void sleep_until_us(TimeUs t_us) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_us / 1'000'000);
  ts.tv_nsec = static_cast<long>((t_us % 1'000'000) * 1000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

PeriodicTimer::PeriodicTimer(TimeUs period_us, TimeUs first_release_us)
    : period_(period_us), start_(first_release_us < 0 ? monotonic_now_us() : first_release_us) {
  if (period_us <= 0) throw std::invalid_argument("PeriodicTimer: period must be positive");
}

PeriodicTimer::PeriodicTimer(TimeUs period_us, PausableTimeBase& base, TimeUs pause_beyond_us)
    : period_(period_us), base_(&base), pause_beyond_us_(pause_beyond_us), start_(base.now_us()) {
  if (period_us <= 0) throw std::invalid_argument("PeriodicTimer: period must be positive");
  if (pause_beyond_us < 0) throw std::invalid_argument("PeriodicTimer: pause limit must not be negative");
}

TimeUs PeriodicTimer::now() const { return base_ != nullptr ? base_->now_us() : monotonic_now_us(); }

// On a base, a pause while asleep moves the release later: sleep again until it has come.
void PeriodicTimer::sleep_until_release(TimeUs release) const {
  if (base_ == nullptr) {
    sleep_until_us(release);
    return;
  }
  do {
    sleep_until_us(base_->monotonic_of(release));
  } while (base_->now_us() < release);
}

Activation PeriodicTimer::wait_next() {
  Activation a;
  TimeUs release = start_ + static_cast<TimeUs>(next_index_) * period_;
  TimeUs now = this->now();
  if (pause_beyond_us_ > 0 && now - release > pause_beyond_us_) {
    // The host did not run this thread (its last step included) for longer than the limit:
    // hold emulated time still for the stall instead of counting missed releases.
    base_->pause(release, now - release);
    now = release;
  }
  if (now > release + period_) {
    // Overrun: skip to the latest release that has already passed.
    const auto skip = static_cast<std::uint64_t>((now - release) / period_);
    a.missed = static_cast<std::uint32_t>(skip);
    next_index_ += skip;
    release = start_ + static_cast<TimeUs>(next_index_) * period_;
  }
  sleep_until_release(release);
  a.woke_us = this->now();
  if (pause_beyond_us_ > 0 && a.woke_us - release > pause_beyond_us_) {
    base_->pause(release, a.woke_us - release);  // the stall came while asleep
    a.woke_us = base_->now_us();
  }
  a.index = next_index_++;
  a.release_us = release;
  ++stats_.activations;
  stats_.missed_releases += a.missed;
  if (a.woke_us - release > stats_.max_latency_us) stats_.max_latency_us = a.woke_us - release;
  return a;
}

PeriodicThread::PeriodicThread(Options options, Step step) : options_(std::move(options)), step_(std::move(step)) {
  if (options_.period_us <= 0) throw std::invalid_argument("PeriodicThread: period must be positive");
  if (options_.pause_beyond_us > 0 && options_.time_base == nullptr) {
    throw std::invalid_argument("PeriodicThread: a pause limit needs a time base");
  }
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  if (options_.cpu >= 0) {
    if (options_.cpu >= CPU_SETSIZE) throw std::invalid_argument("PeriodicThread: no CPU " + std::to_string(options_.cpu));
    CPU_SET(options_.cpu, &cpus);
  }
  auto pin = [&](pthread_attr_t& attr) {
    if (options_.cpu >= 0) pthread_attr_setaffinity_np(&attr, sizeof cpus, &cpus);
  };
  const std::string on_cpu = options_.cpu >= 0 ? ", CPU " + std::to_string(options_.cpu) : std::string();
  pthread_t t{};
  int err = EINVAL;
  if (options_.fifo_priority > 0) {
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pin(attr);
    sched_param sp{};
    sp.sched_priority = options_.fifo_priority;
    pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
    pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
    pthread_attr_setschedparam(&attr, &sp);
    err = pthread_create(&t, &attr, &PeriodicThread::entry, this);
    pthread_attr_destroy(&attr);
    if (err == 0) {
      realtime_ = true;
      note_ = "SCHED_FIFO priority " + std::to_string(options_.fifo_priority) + on_cpu;
    } else {
      note_ = "SCHED_FIFO priority " + std::to_string(options_.fifo_priority) + " not permitted (" + std::strerror(err) +
              (err == EPERM ? ": needs CAP_SYS_NICE or an RLIMIT_RTPRIO of at least " +
                                  std::to_string(options_.fifo_priority)
                            : std::string()) +
              "); running with plain SCHED_OTHER";
    }
  } else {
    note_ = "plain SCHED_OTHER (no real-time priority requested)";
  }
  if (err != 0) {
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pin(attr);
    err = pthread_create(&t, &attr, &PeriodicThread::entry, this);
    pthread_attr_destroy(&attr);
    if (err != 0) throw std::system_error(err, std::generic_category(), "cannot start thread " + options_.name + on_cpu);
    note_ += on_cpu;
  }
  thread_ = static_cast<unsigned long>(t);
  joinable_ = true;
  if (!options_.quiet) std::fprintf(stderr, "visforce: periodic thread '%s': %s\n", options_.name.c_str(), note_.c_str());
}

PeriodicThread::~PeriodicThread() { stop(); }

void PeriodicThread::stop() {
  stop_.store(true);
  if (joinable_) {
    pthread_join(static_cast<pthread_t>(thread_), nullptr);
    joinable_ = false;
  }
}

void* PeriodicThread::entry(void* self) {
  static_cast<PeriodicThread*>(self)->run();
  return nullptr;
}

void PeriodicThread::run() {
  PeriodicTimer timer = options_.time_base != nullptr
                            ? PeriodicTimer(options_.period_us, *options_.time_base, options_.pause_beyond_us)
                            : PeriodicTimer(options_.period_us);
  while (!stop_.load()) {
    const Activation a = timer.wait_next();
    if (stop_.load()) break;
    step_(a);
    activations_.fetch_add(1);
    missed_.fetch_add(a.missed);
    const TimeUs lat = a.woke_us - a.release_us;
    TimeUs prev = max_latency_.load();
    while (lat > prev && !max_latency_.compare_exchange_weak(prev, lat)) {
    }
  }
}

}  // namespace visforce::hal::posix
