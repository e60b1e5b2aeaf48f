// Test helper: captures every frame through one network interface of a network namespace
// (an AF_PACKET socket, no libpcap) and counts the frames that contain given byte strings,
// and the IPv4 UDP datagrams sent to a multicast group (DDS multicast discovery).
// Needs root (CAP_NET_RAW, and CAP_SYS_ADMIN for setns). The socket is made on a thread
// that joined the namespace, so the test's own threads stay in theirs.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <poll.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace gust::deploy {

class PacketCapture {
 public:
  // Starts capturing on `interface` in namespace `netns` (a name of `ip netns`).
  // Throws when the socket cannot be made (message says why).
  PacketCapture(const std::string& netns, const std::string& interface, std::vector<std::string> needles)
      : needles_(std::move(needles)), hits_(needles_.size(), 0) {
    std::string error;
    std::mutex m;
    std::atomic<bool> ready{false};
    thread_ = std::thread([&, netns, interface] {
      const int ns = open(("/var/run/netns/" + netns).c_str(), O_RDONLY | O_CLOEXEC);
      int fd = -1;
      if (ns < 0 || setns(ns, CLONE_NEWNET) != 0) {
        error = "cannot join network namespace " + netns + ": " + std::strerror(errno);
      } else if ((fd = socket(AF_PACKET, SOCK_RAW | SOCK_CLOEXEC, htons(ETH_P_ALL))) < 0) {
        error = std::string("AF_PACKET socket: ") + std::strerror(errno);
      } else {
        sockaddr_ll addr{};
        addr.sll_family = AF_PACKET;
        addr.sll_protocol = htons(ETH_P_ALL);
        addr.sll_ifindex = static_cast<int>(if_nametoindex(interface.c_str()));
        if (addr.sll_ifindex == 0 || bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0)
          error = "cannot bind the capture to " + interface + " in " + netns + ": " + std::strerror(errno);
      }
      if (ns >= 0) close(ns);
      const bool failed = !error.empty();  // the constructor's locals are gone once ready is seen
      {
        std::lock_guard<std::mutex> lock(m);
        ready = true;
      }
      if (failed) {
        if (fd >= 0) close(fd);
        return;
      }
      run(fd);
      close(fd);
    });
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(m);
        if (ready) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    std::lock_guard<std::mutex> lock(m);
    if (!error.empty()) {
      thread_.join();
      throw std::runtime_error(error);
    }
  }
  ~PacketCapture() { stop(); }
  PacketCapture(const PacketCapture&) = delete;
  PacketCapture& operator=(const PacketCapture&) = delete;

  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

  // Frames that contained needle i (as given to the constructor).
  long long hits(size_t i) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return hits_.at(i);
  }
  long long frames() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return frames_;
  }
  long long bytes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return bytes_;
  }
  // Frames holding an IPv4 UDP datagram to a multicast address (224.0.0.0/4).
  long long multicast_udp_frames() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return multicast_udp_frames_;
  }

 private:
  void run(int fd) {
    std::vector<char> frame(65536 + 128);
    while (!stop_) {
      pollfd p{fd, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      const ssize_t n = recv(fd, frame.data(), frame.size(), 0);
      if (n <= 0) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      ++frames_;
      bytes_ += n;
      if (is_multicast_udp(reinterpret_cast<const unsigned char*>(frame.data()), n)) ++multicast_udp_frames_;
      for (size_t i = 0; i < needles_.size(); ++i)
        if (std::search(frame.begin(), frame.begin() + n, needles_[i].begin(), needles_[i].end()) !=
            frame.begin() + n)
          ++hits_[i];
    }
  }

  // Ethernet II (type at 12), IPv4 header from 14: protocol at +9, destination at +16.
  static bool is_multicast_udp(const unsigned char* f, ssize_t n) {
    if (n < 34 || f[12] != 0x08 || f[13] != 0x00) return false;
    return f[14 + 9] == 17 && (f[14 + 16] & 0xF0) == 0xE0;
  }

  std::vector<std::string> needles_;
  mutable std::mutex mutex_;
  std::vector<long long> hits_;
  long long frames_ = 0;
  long long bytes_ = 0;
  long long multicast_udp_frames_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// The bytes of doubles as CDR carries them on a little-endian host (consecutive fields).
inline std::string cdr_doubles(const std::vector<double>& values) {
  std::string out;
  for (double v : values) out.append(reinterpret_cast<const char*>(&v), sizeof v);
  return out;
}

}  // namespace gust::deploy
