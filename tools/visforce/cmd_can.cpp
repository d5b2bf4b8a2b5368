// visforce can dump / play: can-utils-compatible logging and replay of CAN traffic.
//
//   visforce can dump --bus NAME --out FILE [--count N] [--timeout S] [--iface NAME]
//   visforce can play FILE --bus NAME [--no-timing]
//
// --bus NAME is a userspace virtual bus (Unix-domain sockets, hal/posix/unix_can_bus.hpp) that
// other processes (another `visforce can play`, the emulator) send on; --bus socketcan:IF is a
// kernel interface (can0, vcan0). The log is `candump -l` format (hal/posix/candump.hpp).
#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "hal/posix/candump.hpp"
#include "hal/posix/posix_clock.hpp"
#include "hal/posix/socketcan_port.hpp"
#include "hal/posix/unix_can_bus.hpp"
#include "subcommand.hpp"

namespace {

using visforce::TimeUs;
using visforce::cli::Failure;
using visforce::cli::UsageError;
namespace hal = visforce::hal;
namespace posix = visforce::hal::posix;

std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) { g_interrupted.store(true); }

/// A bus opened from a --bus argument: the port, a way to wait for frames, a name for the log.
struct OpenBus {
  std::unique_ptr<posix::UnixCanPort> unix_port;
  std::unique_ptr<posix::SocketCanPort> kernel_port;
  std::string label;

  hal::CanPort& port() {
    if (unix_port) return *unix_port;
    return *kernel_port;
  }
  bool wait(TimeUs timeout_us) {
    return unix_port ? unix_port->wait_readable(timeout_us) : kernel_port->wait_readable(timeout_us);
  }
};

OpenBus open_bus(const std::string& spec) {
  OpenBus b;
  const std::string prefix = "socketcan:";
  try {
    if (spec.rfind(prefix, 0) == 0) {
      const std::string ifname = spec.substr(prefix.size());
      std::string why;
      if (!posix::SocketCanPort::interface_exists(ifname, &why)) {
        throw Failure("cannot open " + spec + ": " + why +
                      " (create a virtual interface with: sudo modprobe vcan && sudo ip link add dev vcan0 type "
                      "vcan && sudo ip link set up vcan0, or use a userspace bus: --bus NAME)");
      }
      b.kernel_port = std::make_unique<posix::SocketCanPort>(ifname);
      b.label = ifname;
    } else {
      if (!posix::UnixCanPort::valid_bus_name(spec)) {
        throw UsageError("bad bus name '" + spec + "': use 1-32 letters, digits, '-', '_' or '.', or socketcan:IFACE");
      }
      b.unix_port = std::make_unique<posix::UnixCanPort>(spec);
      b.label = spec;
    }
  } catch (const UsageError&) {
    throw;
  } catch (const Failure&) {
    throw;
  } catch (const std::exception& e) {
    throw Failure(std::string("cannot open bus ") + spec + ": " + e.what());
  }
  return b;
}

struct DumpArgs {
  std::string bus;
  std::string out;
  std::string iface;
  long long count = 0;
  double timeout_s = 0.0;
};

void run_dump(const DumpArgs& a) {
  if (a.count < 0) throw UsageError("--count must be positive");
  if (a.timeout_s < 0.0) throw UsageError("--timeout must be positive");
  OpenBus bus = open_bus(a.bus);
  std::ofstream file;
  std::ostream* out = &std::cout;
  if (a.out != "-") {
    file.open(a.out, std::ios::out | std::ios::trunc);
    if (!file) throw UsageError("cannot write " + a.out);
    out = &file;
  }
  posix::CandumpWriter writer(*out, a.iface.empty() ? bus.label : a.iface);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // Frames carry monotonic bus time; candump logs carry wall-clock time.
  const TimeUs to_wall = posix::realtime_now_us() - posix::monotonic_now_us();
  const TimeUs start = posix::monotonic_now_us();
  const TimeUs end = a.timeout_s > 0.0 ? start + static_cast<TimeUs>(a.timeout_s * 1e6) : -1;
  std::cerr << "visforce can dump: listening on bus " << bus.label << ", writing " << a.out << std::endl;
  long long written = 0;
  while (!g_interrupted.load() && (a.count == 0 || written < a.count)) {
    const TimeUs now = posix::monotonic_now_us();
    if (end >= 0 && now >= end) break;
    TimeUs wait = 100'000;
    if (end >= 0) wait = std::min(wait, end - now);
    if (!bus.wait(wait)) continue;
    hal::CanFrame f;
    while ((a.count == 0 || written < a.count) && bus.port().receive(f) == hal::HalStatus::ok) {
      writer.write(f, f.timestamp_us + to_wall);
      out->flush();
      ++written;
    }
  }
  std::cerr << "visforce can dump: " << written << " frame(s) written" << std::endl;
}

struct PlayArgs {
  std::string file;
  std::string bus;
  bool no_timing = false;
};

void run_play(const PlayArgs& a) {
  std::ifstream in(a.file);
  if (!in) throw UsageError("cannot read " + a.file);
  OpenBus bus = open_bus(a.bus);
  if (bus.unix_port && bus.unix_port->peer_count() == 0) {
    std::cerr << "visforce can play: warning: no other node is on bus " << bus.label << "; frames go nowhere\n";
  }
  posix::CandumpReader reader(in);
  long long sent = 0;
  long long malformed = 0;
  long long failed = 0;
  bool first = true;
  TimeUs log_t0 = 0;
  TimeUs wall_t0 = 0;
  while (auto item = reader.next()) {
    if (!item->record) {
      std::cerr << a.file << ":" << item->line << ": malformed candump line: " << item->error << " (skipped)\n";
      ++malformed;
      continue;
    }
    const posix::CandumpRecord& r = *item->record;
    if (!a.no_timing) {
      if (first) {
        log_t0 = r.time_us;
        wall_t0 = posix::monotonic_now_us();
      } else {
        const TimeUs due = wall_t0 + (r.time_us - log_t0);
        const TimeUs now = posix::monotonic_now_us();
        if (due > now) std::this_thread::sleep_for(std::chrono::microseconds(due - now));
      }
    }
    first = false;
    hal::CanFrame f = r.frame;
    f.timestamp_us = 0;
    // A generous deadline: a receiver that is slow to read is waited for, not skipped.
    const hal::HalStatus s = bus.port().send(f, posix::monotonic_now_us() + 1'000'000);
    if (s == hal::HalStatus::ok) {
      ++sent;
    } else {
      std::cerr << a.file << ":" << item->line << ": not sent: " << hal::to_string(s) << "\n";
      ++failed;
    }
    if (g_interrupted.load()) break;
  }
  std::cerr << "visforce can play: " << sent << " frame(s) sent to bus " << bus.label;
  if (malformed > 0) std::cerr << ", " << malformed << " malformed line(s) skipped";
  if (failed > 0) std::cerr << ", " << failed << " frame(s) not sent";
  std::cerr << std::endl;
  if (malformed > 0 || failed > 0) throw Failure("", 1);
}

void setup_can(CLI::App& app) {
  auto* can = app.add_subcommand("can", "CAN tools: candump-format logging and replay (userspace or SocketCAN buses)");
  can->require_subcommand(1);

  auto dump_args = std::make_shared<DumpArgs>();
  auto* dump = can->add_subcommand("dump", "write the frames on a bus to a candump -l log");
  dump->add_option("--bus", dump_args->bus, "userspace bus NAME, or socketcan:IFACE")->required();
  dump->add_option("--out", dump_args->out, "log file ('-' for standard output)")->required();
  dump->add_option("--count", dump_args->count, "stop after N frames");
  dump->add_option("--timeout", dump_args->timeout_s, "stop after S seconds");
  dump->add_option("--iface", dump_args->iface, "interface name written in the log (default: the bus name)");
  dump->callback([dump_args] { run_dump(*dump_args); });

  auto play_args = std::make_shared<PlayArgs>();
  auto* play = can->add_subcommand("play", "send the frames of a candump -l log onto a bus (like canplayer)");
  play->add_option("file", play_args->file, "candump -l log")->required();
  play->add_option("--bus", play_args->bus, "userspace bus NAME, or socketcan:IFACE")->required();
  play->add_flag("--no-timing", play_args->no_timing, "send as fast as the bus takes them (ignore time stamps)");
  play->callback([play_args] { run_play(*play_args); });
}

}  // namespace

VISFORCE_SUBCOMMAND(setup_can)
