// Byte readers and writers (see raw.hpp).
#include "raw.hpp"

#include <functional>
#include <map>

#include "msg_json.hpp"

namespace saegt::transport {

namespace {

template <typename T>
class TypedRawReader final : public RawReader {
 public:
  TypedRawReader(Participant& p, const std::string& topic, std::string type, Role role)
      : reader_(p, topic, role), type_(std::move(type)), topic_(topic) {}
  std::size_t take(std::vector<RawSample>& out) override {
    buffer_.clear();
    const std::size_t n = reader_.take(buffer_);
    for (const auto& s : buffer_) {
      RawSample r;
      r.cdr = to_cdr(s.data);
      r.agent_id = s.data.agent_id();
      r.seq = s.data.header().seq();
      r.sim_time_ns = s.data.header().sim_time_ns();
      r.stamp_utc_ns = s.data.header().stamp_utc_ns();
      r.mission_id = s.data.header().mission_id();
      r.receive_wall_ns = s.receive_wall_ns;
      r.receive_monotonic_ns = s.receive_monotonic_ns;
      out.push_back(std::move(r));
    }
    return n;
  }
  ReaderBase& base() override { return reader_; }
  const std::string& type_name() const override { return type_; }
  const std::string& topic() const override { return topic_; }

 private:
  Reader<T> reader_;
  std::string type_, topic_;
  std::vector<Sample<T>> buffer_;
};

template <typename T>
class TypedRawWriter final : public RawWriter {
 public:
  TypedRawWriter(Participant& p, const std::string& topic, Role role) : writer_(p, topic, role) {}
  bool write(const std::string& cdr) override {
    T sample;
    return from_cdr(cdr, sample) && writer_.write(sample);
  }
  int matched() const override { return writer_.matched(); }

 private:
  Writer<T> writer_;
};

struct Factories {
  std::function<std::unique_ptr<RawReader>(Participant&, const std::string&, Role)> reader;
  std::function<std::unique_ptr<RawWriter>(Participant&, const std::string&, Role)> writer;
};

const std::map<std::string, Factories>& factories() {
  static const std::map<std::string, Factories> f = [] {
    std::map<std::string, Factories> m;
#define SAEGT_ADD(Name)                                                                   \
  m["saegt::msg::" #Name] = Factories{                                                    \
      [](Participant& p, const std::string& topic, Role role) {                           \
        return std::unique_ptr<RawReader>(                                                \
            new TypedRawReader<msg::Name>(p, topic, "saegt::msg::" #Name, role));         \
      },                                                                                  \
      [](Participant& p, const std::string& topic, Role role) {                           \
        return std::unique_ptr<RawWriter>(new TypedRawWriter<msg::Name>(p, topic, role)); \
      }};
    SAEGT_FOR_EACH_MSG(SAEGT_ADD)
#undef SAEGT_ADD
    return m;
  }();
  return f;
}

}  // namespace

std::unique_ptr<RawReader> make_raw_reader(Participant& participant, const std::string& topic,
                                           const std::string& type_name, Role role) {
  const auto it = factories().find(type_name);
  return it == factories().end() ? nullptr : it->second.reader(participant, topic, role);
}

std::unique_ptr<RawWriter> make_raw_writer(Participant& participant, const std::string& topic,
                                           const std::string& type_name) {
  const auto it = factories().find(type_name);
  return it == factories().end() ? nullptr
                                 : it->second.writer(participant, topic, role_for_type(type_name));
}

}  // namespace saegt::transport
