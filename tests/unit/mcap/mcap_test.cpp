// The MCAP writer and reader: round trips, the summary, compression, and files cut short.
#include "mcap.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "saegt_test/temp_dir.hpp"

namespace saegt::mcap {
namespace {

std::string payload(std::mt19937& rng, std::size_t n) {
  std::string s(n, '\0');
  for (auto& c : s) c = static_cast<char>(rng() % 7);  // compressible, not constant
  return s;
}

struct Written {
  std::vector<Message> messages;
};

Written write_file(const std::string& path, const WriterOptions& o, int count) {
  Writer w(path, o);
  const auto s1 = w.add_schema("saegt::msg::A", "omgidl",
                               "module saegt { module msg { struct A { long x; }; }; };");
  const auto s2 = w.add_schema("saegt::msg::B", "omgidl", "struct B { long y; };");
  EXPECT_EQ(w.add_schema("saegt::msg::A", "omgidl",
                         "module saegt { module msg { struct A { long x; }; }; };"),
            s1);
  const auto c1 = w.add_channel(s1, "saegt/scout/a", "cdr", {{"qos", "certificate"}});
  const auto c2 = w.add_channel(s2, "saegt/scout/b", "cdr");
  w.add_metadata({"saegt.mission", {{"mission_id", "default/seed=7"}, {"seed", "7"}}});
  std::mt19937 rng(3);
  Written out;
  for (int i = 0; i < count; ++i) {
    Message m;
    m.channel_id = i % 3 == 0 ? c2 : c1;
    m.sequence = static_cast<std::uint32_t>(i + 1);
    m.log_time = 1000 + 10ull * static_cast<std::uint64_t>(i);
    m.publish_time = m.log_time - 3;
    m.data = payload(rng, 100 + static_cast<std::size_t>(i % 50));
    w.write(m);
    out.messages.push_back(m);
  }
  w.close();
  return out;
}

std::vector<Message> read_all(const std::string& path, ReadReport& report) {
  Reader r(path);
  std::vector<Message> got;
  report = r.read([&](const Channel&, const Schema* s, const Message& m) {
    EXPECT_NE(s, nullptr);
    got.push_back(m);
  });
  return got;
}

void expect_same(const std::vector<Message>& a, const std::vector<Message>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].channel_id, b[i].channel_id);
    EXPECT_EQ(a[i].sequence, b[i].sequence);
    EXPECT_EQ(a[i].log_time, b[i].log_time);
    EXPECT_EQ(a[i].publish_time, b[i].publish_time);
    EXPECT_EQ(a[i].data, b[i].data);
  }
}

TEST(Mcap, RoundTripsCompressedAndStoredChunks) {
  test::TempDir dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  for (const std::string compression : {"zstd", ""}) {
    WriterOptions o;
    o.compression = compression;
    o.chunk_size = 4096;  // many chunks
    const std::string path = dir.str() + "/a" + compression + ".mcap";
    const Written w = write_file(path, o, 500);
    ReadReport report;
    const auto got = read_all(path, report);
    EXPECT_TRUE(report.complete) << report.stopped_because;
    EXPECT_GT(report.chunks, 10u);
    expect_same(got, w.messages);
    Reader r(path);
    r.read([](const Channel&, const Schema*, const Message&) {});
    ASSERT_EQ(r.metadata().size(), 1u);
    EXPECT_EQ(r.metadata()[0].entries.at("seed"), "7");
    EXPECT_EQ(r.channels().at(0).metadata.at("qos"), "certificate");
    EXPECT_EQ(r.schemas().at(1).name, "saegt::msg::A");
  }
}

TEST(Mcap, ZstdChunksAreSmallerThanThePayload) {
  test::TempDir dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  const std::string path = dir.str() + "/z.mcap";
  const Written w = write_file(path, WriterOptions{}, 2000);
  std::size_t raw = 0;
  for (const auto& m : w.messages) raw += m.data.size();
  EXPECT_LT(std::filesystem::file_size(path), raw);
}

TEST(Mcap, AFileCutAnywhereReadsItsCompleteChunks) {
  test::TempDir dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  WriterOptions o;
  o.chunk_size = 2048;
  const std::string path = dir.str() + "/full.mcap";
  const Written w = write_file(path, o, 300);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t previous = 0;
  for (std::size_t cut = 40; cut < bytes.size(); cut += 97) {
    const std::string part = dir.str() + "/cut.mcap";
    std::ofstream(part, std::ios::binary | std::ios::trunc) << bytes.substr(0, cut);
    ReadReport report;
    const auto got = read_all(part, report);
    EXPECT_FALSE(report.complete) << "cut at " << cut;
    EXPECT_FALSE(report.stopped_because.empty());
    // What it reads is a prefix of what was written, and it grows with the cut.
    ASSERT_LE(got.size(), w.messages.size());
    expect_same(got, std::vector<Message>(w.messages.begin(),
                                          w.messages.begin() + static_cast<long>(got.size())));
    EXPECT_GE(got.size(), previous);
    previous = got.size();
  }
  EXPECT_GT(previous, 250u);  // all but the last chunk's messages before the summary is cut
}

TEST(Mcap, DamagedChunksAndBadOptionsAreReportedNotCrashed) {
  test::TempDir dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  const std::string path = dir.str() + "/d.mcap";
  write_file(path, WriterOptions{}, 50);
  std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
  f.seekp(400);
  f.put('\x5a');
  f.close();
  ReadReport report;
  read_all(path, report);
  EXPECT_FALSE(report.complete);
  EXPECT_NE(report.stopped_because.find("Chunk"), std::string::npos) << report.stopped_because;
  WriterOptions bad;
  bad.compression = "lz5";
  EXPECT_THROW(Writer(dir.str() + "/x.mcap", bad), std::invalid_argument);
  std::ofstream(dir.str() + "/not.mcap") << "hello, this is not an mcap file at all";
  EXPECT_THROW(Reader(dir.str() + "/not.mcap"), std::runtime_error);
}

}  // namespace
}  // namespace saegt::mcap
