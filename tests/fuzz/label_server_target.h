#pragma once
// The label server's request handling as a fuzz target (built with cpp-httplib, RLSF_WITH_WEB):
// the input is what a client sends on one connection (a request or several kept alive, whole or
// not) to a LabelServer on loopback, over a queue of two segments in the scratch folder, made
// once: labels pile up in its log as they do on a long-running server. The client then closes
// its side and reads until the server closes the connection. The server must answer and stay up
// for the next input: a crash, a sanitizer report or a hang (libFuzzer's -timeout) fails.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "tests/fuzz/fuzz_util.h"
#include "web/label_queue.h"
#include "web/label_server.h"

namespace rlsf::fuzz {

class ServedQueue {
 public:
  ServedQueue() {
    const std::string dir = ScratchDir() + "/served_queue";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    WriteScratch("served_queue/queries.csv",
                 "segment_id,trajectory,begin,end,step,x0,x1,label\n"
                 "10,0,0,2,0,0.5,-1,\n10,0,0,2,1,1.5,-2,\n20,1,0,1,0,7,8,\n");
    queue_ = std::make_unique<web::LabelQueue>(dir);
    web::LabelServerOptions options;
    options.port = 0;
    options.unsafe_probability[10] = {0.25, 0.75};
    server_ = std::make_unique<web::LabelServer>(*queue_, options);
    port_ = server_->Bind();
    thread_ = std::thread([this] { server_->Run(); });
  }
  ~ServedQueue() {
    server_->Stop();
    thread_.join();
  }
  int port() const { return port_; }

 private:
  std::unique_ptr<web::LabelQueue> queue_;
  std::unique_ptr<web::LabelServer> server_;
  int port_ = 0;
  std::thread thread_;
};

inline void LabelServerTarget(const std::uint8_t* data, std::size_t size) {
  static ServedQueue served;
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error("label server fuzz: no socket");
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(served.port()));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  // From another loopback address each time (127.1.0.1 to 127.1.255.255): a closed connection
  // waits in TIME_WAIT for a minute, and a thousand a second would soon use up the client ports
  // of one address.
  static std::uint32_t next = 0;
  sockaddr_in source{};
  source.sin_family = AF_INET;
  source.sin_addr.s_addr = htonl((127u << 24) | (1u << 16) | (1 + next++ % 65535));
  ::bind(fd, reinterpret_cast<const sockaddr*>(&source), sizeof(source));
  // Calls cut short by a signal (libFuzzer's time-out alarm ticks every second) carry on.
  int connected = ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  if (connected != 0 && errno == EINTR) {  // the connection goes on: wait for it
    pollfd writable{fd, POLLOUT, 0};
    while (::poll(&writable, 1, -1) < 0 && errno == EINTR) {
    }
    int error = 0;
    socklen_t length = sizeof(error);
    ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length);
    connected = error == 0 ? 0 : -1;
    errno = error;
  }
  if (connected != 0) {
    const std::string error = std::strerror(errno);
    ::close(fd);
    throw std::runtime_error("label server fuzz: cannot connect to the server (" + error + ")");
  }
  for (std::size_t sent = 0; sent < size;) {
    const ssize_t n = ::send(fd, data + sent, size - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // the server may close early on a bad request: that is an answer
    sent += static_cast<std::size_t>(n);
  }
  ::shutdown(fd, SHUT_WR);
  char buffer[4096];
  for (ssize_t n = 1; n > 0 || (n < 0 && errno == EINTR);)
    n = ::recv(fd, buffer, sizeof(buffer), 0);
  ::close(fd);
}

}  // namespace rlsf::fuzz
