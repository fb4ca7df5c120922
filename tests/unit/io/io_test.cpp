// Serial ports over a real pseudo-terminal pair, and UDP over loopback.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "roachlab/io/pseudo_terminal.hpp"
#include "roachlab/io/serial_port.hpp"
#include "roachlab/io/udp_socket.hpp"

namespace {
using namespace std::chrono_literals;
using roachlab::io::IoError;

std::vector<std::uint8_t> all_bytes() {
  std::vector<std::uint8_t> v(256);
  std::iota(v.begin(), v.end(), 0);  // includes 0x7E/0x7D/0x11/0x13, CR, LF, ^C: must pass raw
  return v;
}

std::vector<std::uint8_t> read_n_from(roachlab::io::SerialPort& port, std::size_t n) {
  std::vector<std::uint8_t> got;
  std::uint8_t buf[512];
  const auto until = std::chrono::steady_clock::now() + 2s;
  while (got.size() < n && std::chrono::steady_clock::now() < until) {
    got.insert(got.end(), buf, buf + port.read_some(buf, sizeof(buf), 50ms));
  }
  return got;
}

TEST(PseudoTerminal, BytesPassRawInBothDirections) {
  roachlab::io::PseudoTerminal pty;
  roachlab::io::SerialPort port(pty.slave_path(), 57600);
  const auto bytes = all_bytes();
  pty.write_all(bytes.data(), bytes.size());
  EXPECT_EQ(read_n_from(port, bytes.size()), bytes);

  port.write_all(bytes.data(), bytes.size());
  std::vector<std::uint8_t> got;
  std::uint8_t buf[512];
  const auto until = std::chrono::steady_clock::now() + 2s;
  while (got.size() < bytes.size() && std::chrono::steady_clock::now() < until) {
    got.insert(got.end(), buf, buf + pty.read_some(buf, sizeof(buf), 50ms));
  }
  EXPECT_EQ(got, bytes);
}

TEST(PseudoTerminal, SymlinkPointsAtTheSlaveAndIsRemoved) {
  const std::string link = "/tmp/roachlab_io_test_" + std::to_string(::getpid()) + "/radio0";
  {
    roachlab::io::PseudoTerminal pty(link);
    roachlab::io::SerialPort port(link, 230400);
    const std::uint8_t hello[] = {0x7E, 0x00, 0x01, 0x8E, 0x71};
    pty.write_all(hello, sizeof(hello));
    EXPECT_EQ(read_n_from(port, sizeof(hello)), std::vector<std::uint8_t>(hello, hello + 5));
  }
  EXPECT_FALSE(std::filesystem::exists(link));
  // The folder it made for the link goes too; a folder that was there already, or that holds
  // something else by then, stays.
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(link).parent_path()));
  const std::filesystem::path dir = std::filesystem::path(link).parent_path();
  std::filesystem::create_directories(dir);
  { roachlab::io::PseudoTerminal pty((dir / "radio0").string()); }
  EXPECT_TRUE(std::filesystem::is_directory(dir)) << "a folder it did not make was removed";
  std::filesystem::remove(dir);
  {
    roachlab::io::PseudoTerminal pty((dir / "radio0").string());
    std::ofstream(dir / "log") << "kept";
  }
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "log"));
  std::filesystem::remove_all(dir);
}

// A file at the link path is somebody's data: the terminal refuses it and leaves it alone; a
// stale link of an earlier run is replaced; a link replaced by someone else is not removed.
TEST(PseudoTerminal, NeverRemovesAFileThatIsNotItsLink) {
  const std::filesystem::path dir = "/tmp/roachlab_io_test_keep_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const auto file = dir / "radio0";
  {
    std::ofstream out(file);
    out << "precious";
  }
  EXPECT_THROW(roachlab::io::PseudoTerminal{file.string()}, IoError);
  ASSERT_TRUE(std::filesystem::is_regular_file(file));
  {
    std::ifstream in(file);
    std::string text;
    in >> text;
    EXPECT_EQ(text, "precious");
  }
  std::filesystem::remove(file);
  std::filesystem::create_directory(file);
  EXPECT_THROW(roachlab::io::PseudoTerminal{file.string()}, IoError);
  EXPECT_TRUE(std::filesystem::is_directory(file));
  std::filesystem::remove(file);

  std::filesystem::create_symlink("/nonexistent/stale", file);
  {
    roachlab::io::PseudoTerminal pty(file.string());
    EXPECT_EQ(std::filesystem::read_symlink(file), pty.slave_path());
    // Somebody else takes the path over while the terminal runs.
    std::filesystem::remove(file);
    std::filesystem::create_symlink("/nonexistent/theirs", file);
  }
  ASSERT_TRUE(std::filesystem::is_symlink(std::filesystem::symlink_status(file)));
  EXPECT_EQ(std::filesystem::read_symlink(file), "/nonexistent/theirs");
  std::filesystem::remove_all(dir);
}

TEST(PseudoTerminal, ReadTimesOutWithNothingToRead) {
  roachlab::io::PseudoTerminal pty;
  roachlab::io::SerialPort port(pty.slave_path(), 115200);
  std::uint8_t buf[16];
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(port.read_some(buf, sizeof(buf), 100ms), 0u);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 90ms);
}

TEST(PseudoTerminal, DeviceVanishingIsAnErrorNotATimeout) {
  auto pty = std::make_unique<roachlab::io::PseudoTerminal>();
  roachlab::io::SerialPort port(pty->slave_path(), 57600);
  pty.reset();  // the USB adapter is unplugged
  std::uint8_t buf[16];
  EXPECT_THROW(port.read_some(buf, sizeof(buf), 200ms), IoError);
}

TEST(SerialPort, AllLinkBaudRatesIncludingNonStandard111111) {
  roachlab::io::PseudoTerminal pty;
  for (int baud : {57600, 111111, 115200, 230400}) {
    EXPECT_NO_THROW(roachlab::io::SerialPort(pty.slave_path(), baud)) << baud;
  }
  EXPECT_THROW(roachlab::io::SerialPort(pty.slave_path(), 9601), IoError);
}

TEST(SerialPort, MissingDeviceAndNonTtyAreClearErrors) {
  try {
    roachlab::io::SerialPort port("/dev/ttyUSB_does_not_exist", 57600);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/ttyUSB_does_not_exist"), std::string::npos);
  }
  EXPECT_THROW(roachlab::io::SerialPort("/dev/null", 57600), IoError);
}

TEST(UdpSocket, LoopbackUnicastRoundTrip) {
  roachlab::io::UdpSocket server("127.0.0.1", 0);
  roachlab::io::UdpSocket client("127.0.0.1", 0);
  const std::uint8_t ping[] = {1, 2, 3, 4, 5};
  client.send_to(ping, sizeof(ping), {"127.0.0.1", server.local_port()});
  std::uint8_t buf[64];
  roachlab::io::Endpoint from;
  ASSERT_EQ(server.receive(buf, sizeof(buf), &from, 1000ms), sizeof(ping));
  EXPECT_EQ(from.port, client.local_port());
  EXPECT_EQ(from.address, "127.0.0.1");
  EXPECT_EQ(std::vector<std::uint8_t>(buf, buf + 5), std::vector<std::uint8_t>(ping, ping + 5));
  EXPECT_EQ(server.receive(buf, sizeof(buf), &from, 50ms), 0u);
  EXPECT_THROW(client.send_to(ping, 1, {"not-an-ip", 1}), IoError);
}

}  // namespace
